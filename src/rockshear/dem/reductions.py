"""Sums and maxima over per-element results, in a fixed order.

A loop that adds into one running sum (or keeps one running maximum) is a serial chain
LLVM will not vectorise without fastmath. The kernels store one result per element
instead, and these reduce the array afterwards with four running values: the same bits on
every run, and four independent chains instead of one.
"""

from numba import njit


@njit(cache=True, error_model="numpy", inline="always")
def ordered_sum(values, n):
    """Sum of values[:n]: element k goes to running sum k % 4, the four are then added."""
    a0 = a1 = a2 = a3 = 0.0
    m = n - n % 4
    for k in range(0, m, 4):
        a0 += values[k]
        a1 += values[k + 1]
        a2 += values[k + 2]
        a3 += values[k + 3]
    for k in range(m, n):
        a0 += values[k]
    return (a0 + a1) + (a2 + a3)


@njit(cache=True, error_model="numpy", inline="always")
def largest_value(values, n):
    """max(values[:n]), 0 for n = 0 (the values are squared distances); exact in any order."""
    a0 = a1 = a2 = a3 = 0.0
    m = n - n % 4
    for k in range(0, m, 4):
        a0 = max(a0, values[k])
        a1 = max(a1, values[k + 1])
        a2 = max(a2, values[k + 2])
        a3 = max(a3, values[k + 3])
    for k in range(m, n):
        a0 = max(a0, values[k])
    return max(max(a0, a1), max(a2, a3))


@njit(cache=True, error_model="numpy", inline="always")
def chunk_start(n, chunks, c):
    """First element of chunk c when 0:n is split into ``chunks`` contiguous chunks (chunk c
    is chunk_start(c):chunk_start(c + 1)); chunk_start(chunks) = n."""
    return n * c // chunks
