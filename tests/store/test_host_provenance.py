"""A file says which CPU made it and with which numeric packages: the same config and code
have given another realisation on another CPU, so this is what tells two files apart."""

from importlib import metadata

import llvmlite.binding as llvm

from rockshear.store.provenance import HOST_KEYS, NUMERIC_PACKAGES, host_provenance, provenance


def test_host_provenance_names_this_cpu_and_the_installed_versions(monkeypatch):
    monkeypatch.delenv("NUMBA_CPU_NAME", raising=False)
    monkeypatch.delenv("NUMBA_CPU_FEATURES", raising=False)
    host = host_provenance()
    assert tuple(host) == HOST_KEYS
    assert host["host_cpu"] == llvm.get_host_cpu_name()
    assert host["numba_cpu_name"] == "host" and host["numba_cpu_features"] == "host"
    for name in NUMERIC_PACKAGES:
        assert host[f"{name}_version"] == metadata.version(name)


def test_a_chosen_numba_target_is_recorded_as_chosen(monkeypatch):
    monkeypatch.setenv("NUMBA_CPU_NAME", "znver3")
    monkeypatch.setenv("NUMBA_CPU_FEATURES", "+avx2,+fast-gather")
    host = host_provenance()
    assert host["numba_cpu_name"] == "znver3"
    assert host["numba_cpu_features"] == "+avx2,+fast-gather"


def test_every_file_provenance_carries_the_host():
    assert set(HOST_KEYS) <= set(provenance())
