"""Small 3-vector and quaternion helpers for the numba kernels.

Vectors are passed as separate scalars and returned as tuples so that the hot loops
allocate nothing. Quaternions are (w, x, y, z) with w the scalar part; a unit quaternion
``q`` maps a body-frame vector ``b`` to the world frame as ``R(q) b``.
"""

import math

import numpy as np
from llvmlite import ir
from numba import njit, types
from numba.core import cgutils
from numba.extending import intrinsic


@intrinsic
def fma(typingctx, a, b, c):
    """a * b + c with one rounding (the llvm.fma intrinsic, a hardware FMA)."""
    sig = types.float64(types.float64, types.float64, types.float64)

    def codegen(context, builder, signature, args):
        fn = cgutils.get_or_insert_function(
            builder.module,
            ir.FunctionType(ir.DoubleType(), [ir.DoubleType()] * 3),
            "llvm.fma.f64",
        )
        return builder.call(fn, args)

    return sig, codegen


@njit(cache=True, error_model="numpy", inline="always")
def dot(ax, ay, az, bx, by, bz):
    return fma(ax, bx, fma(ay, by, az * bz))


@njit(cache=True, error_model="numpy", inline="always")
def cross(ax, ay, az, bx, by, bz):
    return fma(ay, bz, -(az * by)), fma(az, bx, -(ax * bz)), fma(ax, by, -(ay * bx))


@njit(cache=True, error_model="numpy", inline="always")
def rotate_to_world(w, x, y, z, bx, by, bz):
    """R(q) b for the unit quaternion q = (w, x, y, z)."""
    # t = 2 (q_vec x b); R b = b + w t + q_vec x t  (two cross products, no matrix)
    tx, ty, tz = cross(x, y, z, bx, by, bz)
    tx, ty, tz = 2.0 * tx, 2.0 * ty, 2.0 * tz
    ux, uy, uz = cross(x, y, z, tx, ty, tz)
    return bx + w * tx + ux, by + w * ty + uy, bz + w * tz + uz


@njit(cache=True, error_model="numpy", inline="always")
def rotate_to_body(w, x, y, z, wx, wy, wz):
    """R(q)^T w: the world vector w expressed in the body frame."""
    x, y, z = -x, -y, -z
    tx, ty, tz = cross(x, y, z, wx, wy, wz)
    tx, ty, tz = 2.0 * tx, 2.0 * ty, 2.0 * tz
    ux, uy, uz = cross(x, y, z, tx, ty, tz)
    return wx + w * tx + ux, wy + w * ty + uy, wz + w * tz + uz


@njit(cache=True, error_model="numpy", inline="always")
def inverse_norm(norm_sq):
    """1 / sqrt(norm_sq) for a quaternion one step away from unit length.

    One step changes |q|^2 by about (omega dt / 2)^2, so with u = norm_sq - 1 the series
    1 - u/2 + 3u^2/8 - 5u^3/16 (truncation 35u^4/128, below 3e-17 for |u| < 1e-4) replaces
    the root and the division; larger departures take the exact formula.
    """
    u = norm_sq - 1.0
    if abs(u) < 1e-4:
        return 1.0 + u * (-0.5 + u * (0.375 - 0.3125 * u))
    return 1.0 / math.sqrt(norm_sq)


@njit(cache=True, error_model="numpy", inline="always")
def quaternion_rate(w, x, y, z, ox, oy, oz):
    """dq/dt = 1/2 q (0, omega_body) for the body-frame angular velocity omega_body."""
    return (
        0.5 * (-x * ox - y * oy - z * oz),
        0.5 * (w * ox + y * oz - z * oy),
        0.5 * (w * oy + z * ox - x * oz),
        0.5 * (w * oz + x * oy - y * ox),
    )


def quaternion_from_matrix(rotation):
    """Unit quaternion (w, x, y, z) of a proper rotation matrix (numpy, not jitted)."""
    m = np.asarray(rotation, dtype=np.float64)
    trace = np.trace(m)
    if trace > 0.0:
        s = 2.0 * np.sqrt(trace + 1.0)
        q = [0.25 * s, (m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s]
    else:
        i = int(np.argmax(np.diag(m)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * np.sqrt(1.0 + m[i, i] - m[j, j] - m[k, k])
        q = [0.0, 0.0, 0.0, 0.0]
        q[0] = (m[k, j] - m[j, k]) / s
        q[1 + i] = 0.25 * s
        q[1 + j] = (m[j, i] + m[i, j]) / s
        q[1 + k] = (m[k, i] + m[i, k]) / s
    q = np.array(q)
    return q / np.linalg.norm(q) * (1.0 if q[0] >= 0.0 else -1.0)


def matrix_from_quaternion(q):
    """Rotation matrix R(q) (numpy, not jitted)."""
    w, x, y, z = np.asarray(q, dtype=np.float64) / np.linalg.norm(q)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def random_rotation(rng):
    """A rotation matrix drawn uniformly over SO(3) (Shoemake's method)."""
    u1, u2, u3 = rng.random(3)
    q = np.array(
        [
            np.sqrt(u1) * np.cos(2 * np.pi * u3),
            np.sqrt(1 - u1) * np.sin(2 * np.pi * u2),
            np.sqrt(1 - u1) * np.cos(2 * np.pi * u2),
            np.sqrt(u1) * np.sin(2 * np.pi * u3),
        ]
    )
    return matrix_from_quaternion(q)
