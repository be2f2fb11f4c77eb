"""CasADi functions called through their buffers: no conversion of inputs and outputs per
call (~2 us instead of ~100 us for a small function; the simulator's hot calls)."""

from __future__ import annotations

import numpy as np

from ..interrupts import through


class Buffered:
    """A CasADi Function called through its buffer (:meth:`casadi.Function.buffer`):
    preallocated dense inputs and outputs, no conversion per call (~2 us instead of
    ~100 us for a small function). Inputs are copied in column-major order (an (m, n)
    CasADi matrix is an (n, m) C-ordered array); outputs are returned as copies, flat."""

    def __init__(self, fn):
        self._buf, self._eval = fn.buffer()
        self.ins = [np.zeros(fn.nnz_in(i)) for i in range(fn.n_in())]
        self.outs = [np.zeros(fn.nnz_out(i)) for i in range(fn.n_out())]
        for i, a in enumerate(self.ins):
            self._buf.set_arg(i, memoryview(a))
        for i, a in enumerate(self.outs):
            self._buf.set_res(i, memoryview(a))

    def stats(self) -> dict:
        """The statistics of the last call (an integrator's steps: ``nsteps``)."""
        return self._buf.stats()

    def __call__(self, *args):
        for a, x in zip(self.ins, args):
            a[:] = np.ravel(x)
        through(self._eval)
        return [o.copy() for o in self.outs]
