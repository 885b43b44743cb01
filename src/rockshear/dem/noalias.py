"""Kernels compiled with numba's ``noalias`` flag: a promise that no two array arguments
share memory.

Without the promise, LLVM must assume that a store to one array (a contact's force) may
change an array read through an index (a sphere's position), and it keeps such a loop
scalar. With it, the pair force loop runs four contacts per instruction (AVX2 gathers of the
spheres' data, whole-vector loads and stores of the contacts' columns).

The flag is numba's own (its parallel backend sets it for loops it has proven free of
aliasing); ``pipeline_class`` is numba's documented hook for a custom compiler. A kernel
compiled this way must only ever receive distinct, non-overlapping arrays.
"""

from numba.core.compiler import CompilerBase, DefaultPassBuilder


class NoAliasCompiler(CompilerBase):
    """numba's nopython pipeline with every array argument marked ``noalias``."""

    def define_pipelines(self):
        self.state.flags.noalias = True
        return [DefaultPassBuilder.define_nopython_pipeline(self.state)]
