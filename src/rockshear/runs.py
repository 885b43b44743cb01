"""The edges of a run: a specimen file, or a direct shear test from a specimen file to a run
file, with progress on stderr, checkpoints and resume. Physics stays in `protocol`."""

import hashlib
import json
import logging
import os
import sys
import time
from pathlib import Path

import numpy as np

from .dem.cache import prepare_kernels
from .errors import InputError, OutputError, QualityError
from .pipeline import stages
from .protocol.direct_shear import (
    RECORDED,
    Checkpointer,
    CorruptCheckpoint,
    DirectShearTest,
    Interrupted,
    read_checkpoint,
)
from .protocol.specimen import generate_specimen
from .store import io
from .store.provenance import engine_version

logger = logging.getLogger(__name__)


class Progress:
    """One status line on stderr: redrawn in a terminal, a line every ``every`` s in a log.

    Without a ``stream`` the lines go through the ``rockshear.runs`` logger (INFO, warnings
    at WARNING), so ``rockshear -q`` or ``logging.getLogger("rockshear").setLevel(...)``
    silences them; with one they are written to it as they are.
    """

    def __init__(self, label, stream=None, every=10.0):
        self.label = label
        self.stream = stream
        self.tty = getattr(stream or sys.stderr, "isatty", lambda: False)()
        self.every = 0.5 if self.tty else every
        self.last = 0.0
        self.started = time.monotonic()
        self.steps_at_start = None

    def say(self, message, level=logging.INFO):
        """A line of its own (over the status line in a terminal)."""
        prefix = "\r\033[K" if self.tty else ""
        if self.stream is None:
            if not logger.isEnabledFor(level):
                return
            if prefix:
                sys.stderr.write(prefix)
            logger.log(level, f"{self.label}: {message}")
            return
        self.stream.write(f"{prefix}{self.label}: {message}\n")
        self.stream.flush()

    def warn(self, message):
        """A "warning: ..." line, at WARNING through the logger."""
        self.say(f"warning: {message}", logging.WARNING)

    def update(self, phase, a, b, sim=None):
        if self.stream is None and not logger.isEnabledFor(logging.INFO):
            return
        now = time.monotonic()
        if now - self.last < self.every:
            return
        self.last = now
        if phase == "consolidation":
            text = f"consolidation, stress error {a:.1%}, unbalanced force ratio {b:.2g}"
        else:
            elapsed = now - self.started
            rate = a / elapsed if elapsed > 0 else 0.0
            eta = (b - a) / rate if rate > 0 else float("nan")
            filled = int(30 * a / b)
            bar = "#" * filled + "." * (30 - filled)
            text = f"[{bar}] shear strain {a:.2%} of {b:.2%}"
            if self.steps_at_start is not None and sim is not None:
                text += f", {(sim.step - self.steps_at_start) / elapsed:.0f} steps/s"
            if np.isfinite(eta):
                text += f", {eta / 60:.1f} min left"
        if self.stream is None and not self.tty:
            logger.info(f"{self.label}: {text}")
            return
        stream = self.stream or sys.stderr  # a terminal's status line: redrawn, not logged
        end = "" if self.tty else "\n"
        prefix = "\r\033[K" if self.tty else ""
        stream.write(f"{prefix}{self.label}: {text}{end}")
        stream.flush()


def check_output(output, inputs=(), overwrite=False):
    """Refuse, before any simulation, an output that is an input (always), that exists
    (unless ``overwrite``) or whose folder cannot be written."""
    output = Path(output)
    for given in inputs:
        if Path(given).exists() and output.resolve() == Path(given).resolve():
            raise OutputError(f"-o: {output} is the input file {given}; choose another output")
    if output.exists() and not overwrite:
        raise OutputError(f"-o: {output} exists; pass --overwrite to replace it")
    folder = output.parent
    try:
        folder.mkdir(parents=True, exist_ok=True)
        probe = folder / f".{output.name}.probe-{os.getpid()}"
        probe.write_bytes(b"")
        probe.unlink()
    except OSError as error:
        raise OutputError(f"-o: cannot write in {folder}: {error.strerror}") from None


MIB = 1024 * 1024


def expected_run_bytes(config, specimen):
    """About the size of a run file and its checkpoint, uncompressed (an upper bound of the
    netCDF file): the records, and per snapshot each clump's pose and ~8 contacts; the tiny
    campaign's 91 clumps: 0.3 MB of run file, 0.9 MB of checkpoint."""
    t = config["test"]
    records = int(t["max_shear_strain"] / t["output_interval_strain"]) + 2
    bodies = len(specimen.mass)
    spheres = int(sum(len(specimen.template_members[k]) for k in specimen.template))
    snapshot = bodies * (10 * 8 + 8 * (3 * 8 * 4 + 3 * 8))
    run = records * len(RECORDED) * 8 + len(t["snapshot_strains"]) * snapshot + spheres * 48
    # the checkpoint holds as much, and the engine's state: ~3 kB per sphere (contact lists)
    return 2 * run + 4096 * spheres


def check_free_space(output, needed):
    """Refuse, before simulating, a folder without room for the expected output."""
    folder = Path(output).parent
    try:
        stat = os.statvfs(folder)
    except OSError:
        return
    free = stat.f_bavail * stat.f_frsize
    needed = needed + MIB  # and a margin: logs, the lock, metadata
    if free < needed:
        raise OutputError(
            f"-o: no space left on device: {folder} has {free / MIB:.2f} MB free, the run "
            f"needs about {needed / MIB:.1f} MB"
        )


class OutputLock:
    """``OUTPUT.lock``, created exclusively and holding the writer's pid: a second writer of
    the same output is refused and told the first one's pid; a lock whose process is gone
    (a killed run) is taken over with a warning. Removed at the end, also on failure."""

    def __init__(self, output, warn=None):
        output = Path(output)
        self.output = output
        self.path = output.with_name(output.name + ".lock")
        self.warn = warn or (lambda message: logger.warning(f"warning: {message}"))
        self.held = False

    @staticmethod
    def _alive(pid):
        try:
            os.kill(pid, 0)
        except ProcessLookupError:
            return False
        except PermissionError:
            return True  # another user's process
        return True

    def _holder(self, path=None):
        try:
            return int((path or self.path).read_text().split()[0])
        except (OSError, ValueError, IndexError):
            return None

    def __enter__(self):
        for _ in range(5):
            try:
                fd = os.open(self.path, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
            except FileExistsError:
                pid = self._holder()
                if pid is None:  # being written this instant, or empty: look again
                    time.sleep(0.2)
                    pid = self._holder()
                if pid is not None and pid != os.getpid() and self._alive(pid):
                    raise OutputError(
                        f"-o: {self.output} is being written by process {pid} (lock "
                        f"{self.path}); wait for it to finish"
                    ) from None
                # stale: moved aside (atomic), unless another process took it over meanwhile
                aside = self.path.with_name(f"{self.path.name}.stale-{os.getpid()}")
                try:
                    os.replace(self.path, aside)
                except FileNotFoundError:
                    continue
                taken = self._holder(aside)
                if taken != pid:
                    os.replace(aside, self.path)  # a live writer's lock: put it back
                    continue
                aside.unlink(missing_ok=True)
                self.warn(f"stale lock {self.path} of process {pid} (not running) taken over")
                continue
            except OSError as error:
                raise OutputError(
                    f"-o: cannot create the lock {self.path}: {error.strerror}"
                ) from None
            try:
                with os.fdopen(fd, "w") as f:
                    f.write(f"{os.getpid()}\n")
            except OSError as error:
                self.path.unlink(missing_ok=True)
                raise OutputError(
                    f"-o: cannot write the lock {self.path}: {error.strerror}"
                ) from None
            self.held = True
            return self
        raise OutputError(f"-o: cannot take the lock {self.path}: it keeps changing hands")

    def __exit__(self, *exc):
        if self.held and self._holder() == os.getpid():
            self.path.unlink(missing_ok=True)
        self.held = False
        return False


def check_specimen_box(config, specimen, path):
    """Refuse a specimen made in another box than the config's specimen.box: its clumps
    would sit in the wrong walls (porosity 0.9, no shear stress), and the run exit 0."""
    try:
        made = json.loads(specimen.metadata["config"])["specimen"]["box"]
    except (KeyError, TypeError, ValueError):
        return  # a file from before the slice was recorded: nothing to compare
    box = config["specimen"]["box"]

    def text(b):
        return (
            f"{b['length']:g} x {b['width']:g} x {b['height']:g} m, wing_length "
            f"{b['wing_length']:g} m"
        )

    if any(not np.isclose(made.get(k, np.nan), v, rtol=1e-9, atol=0) for k, v in box.items()):
        raise InputError(
            f"SPECIMEN: {path} was made in a box of {text(made)}, but the config's "
            f"specimen.box is {text(box)}; shear it with the config it was made with (--config)"
        )


def make_specimen(config, gradation, seed, output, stream=None, overwrite=False):
    check_output(output, overwrite=overwrite)
    check_free_space(output, 0)  # a specimen file is small: the margin
    progress = Progress(f"specimen {gradation} seed {seed}", stream)
    with OutputLock(output, progress.warn):
        return _make_specimen(config, gradation, seed, output, progress)


def _make_specimen(config, gradation, seed, output, progress):
    prepare_kernels()
    specimen = generate_specimen(config, gradation, seed, progress=progress.say)
    dataset = io.specimen_dataset(specimen, stages.specimen_slice(config, gradation))
    io.write_file(dataset, output)
    m = specimen.metadata
    progress.say(
        f"wrote {output}: {m['particle_count']} clumps, bulk density {m['bulk_density']:.1f} "
        f"kg/m3, porosity {m['porosity']:.3f}, coordination {m['coordination_number']:.2f}"
    )
    return specimen


def run_key(config, specimen, normal_stress_kpa, stiffness):
    """Identifies what a checkpoint may be resumed for: parameters, specimen, engine code."""
    digest = hashlib.sha1()
    for part in (
        json.dumps(stages.shear_slice(config), sort_keys=True),
        repr((float(normal_stress_kpa), float(stiffness), engine_version())),
    ):
        digest.update(part.encode())
    digest.update(np.ascontiguousarray(specimen.position).tobytes())
    digest.update(np.ascontiguousarray(specimen.template_orientation).tobytes())
    return digest.hexdigest()


class _ShearProgress(Progress):
    def update(self, phase, a, b):
        super().update(phase, a, b, self.sim)


def run_direct_shear(
    config,
    specimen_path,
    normal_stress_kpa,
    stiffness,
    output,
    resume=False,
    stream=None,
    interrupt_after_checkpoints=None,
    strict=False,
    overwrite=False,
):
    """Consolidate and shear one specimen; write the run file atomically.

    With ``resume`` a checkpoint next to the output (``OUTPUT.checkpoint.npz``) is continued;
    the result equals an uninterrupted run bit for bit.
    """
    # a resumed run replaces nothing finished: its output does not exist yet
    check_output(output, [specimen_path], overwrite=overwrite)
    prepare_kernels()
    specimen = io.read_specimen(specimen_path)
    check_specimen_box(config, specimen, specimen_path)
    check_free_space(output, expected_run_bytes(config, specimen))
    label = f"shear {specimen.gradation} {normal_stress_kpa:g} kPa k={stiffness:g}"
    progress = _ShearProgress(label, stream)
    with OutputLock(output, progress.warn):
        return _shear(
            config,
            specimen,
            specimen_path,
            normal_stress_kpa,
            stiffness,
            Path(output),
            resume,
            progress,
            interrupt_after_checkpoints,
            strict,
        )


def _resumable(checkpoint_path, progress):
    """The checkpoint's arrays, or None: a corrupt one is reported and set aside."""
    try:
        return read_checkpoint(checkpoint_path)
    except CorruptCheckpoint as error:
        aside = checkpoint_path.with_name(checkpoint_path.name + ".corrupt")
        os.replace(checkpoint_path, aside)
        progress.warn(
            f"checkpoint {checkpoint_path} is corrupt ({error}); moved to {aside}, "
            "starting from the beginning"
        )
        return None


def _shear(
    config,
    specimen,
    specimen_path,
    normal_stress_kpa,
    stiffness,
    output,
    resume,
    progress,
    interrupt_after_checkpoints,
    strict,
):
    test = DirectShearTest(specimen, config, normal_stress_kpa * 1e3, stiffness)
    progress.sim = test.sim
    checkpoint_path = output.with_name(output.name + ".checkpoint.npz")
    checkpointer = Checkpointer(
        checkpoint_path,
        config["test"]["checkpoint_minutes"],
        interrupt_after_checkpoints,
        warn=progress.warn,
    )
    key = run_key(config, specimen, normal_stress_kpa, stiffness)
    test.state["run_key"] = key
    found = resume and checkpoint_path.exists()
    arrays = _resumable(checkpoint_path, progress) if found else None
    if arrays is not None:
        saved = json.loads(str(arrays["test.state"])).get("run_key")
        if saved == key:
            test.restore(arrays)
            progress.say(f"resumed from {checkpoint_path} at step {test.sim.step}")
        else:
            progress.say(f"{checkpoint_path} belongs to other parameters: starting afresh")
    elif resume and not found:
        progress.say(f"no checkpoint at {checkpoint_path}: starting from the beginning")
    progress.say(
        f"dt = {test.sim.dt:.3g} s, box velocity {test.shear_velocity:.3g} m/s, inertial "
        f"number {test.inertial_number:.2g}, {len(specimen.mass)} clumps"
    )
    try:
        if test.state["phase"] == "consolidation":
            test.consolidate(progress)
            c = test.state["consolidation"]
            progress.say(
                f"consolidated in {c['consolidation_time']:.3f} s: stress error "
                f"{c['consolidation_stress_error']:.2%}, unbalanced force ratio "
                f"{c['consolidation_unbalanced_force_ratio']:.2g}, porosity "
                f"{c['consolidated_porosity']:.3f}"
            )
        progress.steps_at_start = test.sim.step
        progress.started = time.monotonic()
        test.shear(progress, checkpoint=checkpointer)
    except KeyboardInterrupt:
        if test.state["phase"] == "shearing" and checkpointer.write(test):
            progress.say("interrupted: checkpoint written, continue with --resume")
        raise
    except Interrupted as stop:
        progress.say(f"{stop}; continue with --resume")
        raise
    for warning in test.state["warnings"]:
        progress.warn(warning)
    # the shear slice holds the box: figures and VTK draw it without the specimen file
    dataset = io.run_dataset(test, specimen_path, stages.shear_slice(config), RECORDED)
    io.write_file(dataset, output)
    checkpoint_path.unlink(missing_ok=True)
    tau = dataset["shear_stress"].data
    progress.say(f"wrote {output}: peak shear stress {tau.max() / 1e3:.1f} kPa")
    quality = str(dataset.attrs["quality"])
    if quality != "passed":
        for reason in quality.removeprefix("failed: ").split("; "):
            progress.say(f"quality gate failed: {reason}", logging.WARNING)
        if strict or config["test"]["strict_quality"]:
            raise QualityError(f"{output}: run marked {quality}")
    return dataset
