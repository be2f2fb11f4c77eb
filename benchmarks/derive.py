"""Timings of the symbolic layer: the derive command and the generated closed forms.

    python benchmarks/derive.py

Printed: wall time of `vibro-design derive --json` from the cache and with --fresh (sympy
derivation on the spot), the wall time of regenerating the functions, and the speed ratio of
the generated numpy phase integrals to the hand-written ones of vibro_design.kernel.
"""

from __future__ import annotations

import subprocess
import sys
import time
import timeit

import numpy as np


def wall(cmd: list[str]) -> float:
    t = time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    return time.perf_counter() - t


def main() -> None:
    py = sys.executable
    base = [py, "-c", "from vibro_design.cli import main; main()", "derive", "--json"]
    print(f"derive --json (cache):   {min(wall(base) for _ in range(3)):.2f} s")
    print(f"derive --json --fresh:   {wall(base + ['--fresh']):.2f} s")
    gen = [py, "-c", "from vibro_design.symbolic.codegen import generate_source as g; g()"]
    print(f"generate the functions:  {wall(gen):.2f} s")

    from vibro_design import kernel
    from vibro_design.symbolic import _generated as G

    def _G(s, th0, th, A, B, muW, mu):
        return kernel.G(s, th0, th, A, mu * B, muW)

    def _X(s, th0, th, A, B, muW, mu):
        return kernel.X(s, th0, th, A, mu * B, muW)

    rng = np.random.default_rng(0)
    # 64 points: the size of the cycle model's vectors (a sweep of speeds); 100 000: a large grid
    for n in (64, 100_000):
        a = (rng.choice([-1.0, 1.0], n), rng.uniform(-5, 5, n), rng.uniform(-5, 5, n),
             rng.uniform(-5, 5, n), rng.uniform(0, 5, n), rng.uniform(0, 3, n), 0.5)  # fmt: skip
        reps = 2000 if n < 1000 else 20
        for name, hand, generated in (("G", _G, G.G), ("X", _X, G.X)):
            th = min(timeit.repeat(lambda h=hand, a=a: h(*a), number=reps, repeat=3))
            tg = min(timeit.repeat(lambda f=generated, a=a: f(*a), number=reps, repeat=3))
            print(
                f"{name}: hand-written {th / reps * 1e6:.1f} us, generated {tg / reps * 1e6:.1f} us"
                f" per {n} points; generated/hand = {tg / th:.2f}"
            )


if __name__ == "__main__":
    main()
