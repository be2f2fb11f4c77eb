"""The general slip's right-hand side compiled to machine code (C by CasADi, a C compiler).

CVODES spends most of a general slip evaluating the right-hand side and its Jacobian; in
CasADi's SX virtual machine these cost ~5 and ~6 us per call for the paper preset. The same
expressions generated as C (:class:`casadi.CodeGenerator`, the function and its Jacobian)
and built by the system's C compiler (``cc``, ``-O2``, no fast-math: the same IEEE operations
in the same order, so the same numbers up to the libm's last bit) make the whole slip ~25 %
faster. The library is kept in a cache directory under the hash of its source
(``$XDG_CACHE_HOME/vibro-design`` or ``~/.cache/vibro-design``; written to a temporary name
and renamed, so a concurrent or interrupted build leaves no half-written library); where no
compiler runs, or ``VIBRO_DESIGN_NO_CC`` is set, the caller keeps the SX expressions.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import tempfile

import numpy as np


def cache_dir() -> str:
    """The directory of the compiled libraries."""
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return os.path.join(base, "vibro-design")


def compiled(name: str, fn):
    """``fn`` (a CasADi Function) and its Jacobian compiled to C, loaded as an external
    Function of the same inputs and outputs, or None where that cannot be done."""
    import casadi as ca

    if os.environ.get("VIBRO_DESIGN_NO_CC"):
        return None
    cc = shutil.which(os.environ.get("CC", "cc")) or shutil.which("gcc")
    if cc is None:
        return None
    cg = ca.CodeGenerator(f"{name}.c", {"with_header": False})
    cg.add(fn)
    cg.add(fn.jacobian())
    src = cg.dump()
    key = hashlib.sha256((src + ca.__version__).encode()).hexdigest()[:24]
    folder = cache_dir()
    lib = os.path.join(folder, f"{name}_{key}.so")
    try:
        if not os.path.exists(lib):
            os.makedirs(folder, exist_ok=True)
            _build(cc, src, folder, lib)
        return ca.external(fn.name(), lib)
    except (OSError, RuntimeError, subprocess.SubprocessError):
        return None


def _build(cc: str, src: str, folder: str, lib: str) -> None:
    """Compile ``src`` to the shared library ``lib`` (atomically: temporary name, rename)."""
    fd, tmp = tempfile.mkstemp(suffix=".so", dir=folder)
    os.close(fd)
    c_file = tmp[:-3] + ".c"
    try:
        with open(c_file, "w") as fh:
            fh.write(src)
        subprocess.run(
            [cc, "-O2", "-fPIC", "-shared", c_file, "-o", tmp, "-lm"],
            check=True,
            capture_output=True,
            timeout=120,
        )
        os.replace(tmp, lib)
    finally:
        for f in (tmp, c_file):
            if os.path.exists(f):
                os.remove(f)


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
        from ..interrupts import through

        for a, x in zip(self.ins, args):
            a[:] = np.ravel(x)
        through(self._eval)
        return [o.copy() for o in self.outs]
