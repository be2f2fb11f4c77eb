"""The paper's printed equations, transcribed as they are printed (symbols of :mod:`.model`).

Each entry keeps the paper's LaTeX verbatim (``latex``) beside a sympy transcription
(``expr``) built term by term from the print, without rearranging it. Where the print uses
d_2 (eqs. 10-11) or d_1, d_2 (eq. 21) the transcription keeps them; the comparison
substitutes the adopted geometry (d_2 = a H, d_1 = sqrt(3) d_2).
"""

from __future__ import annotations

from functools import cache

import sympy as sp

from .model import H, I, M, a, d1, d2, g, h_o, m, mu, omega, r, th1, th2, th3, theta

S3 = sp.sqrt(3)
half = sp.Rational(1, 2)


@cache
def printed() -> dict:
    """Equation id -> dict(expr=..., latex=...) (some equations have several parts)."""
    phi = sp.Symbol("phi_i", real=True)
    xdd = sp.Symbol("xddot", real=True)
    F = sp.Symbol("F_sum", real=True)
    out = {}
    out["3"] = {
        "expr": {
            "f_x": -m * r * omega**2 * sp.sin(phi) * sp.sin(theta),
            "f_y": m * r * omega**2 * sp.cos(phi) * sp.sin(theta),
            "f_z": -m * g - m * r * omega**2 * sp.cos(theta),
            "n_x": -m * g * r * sp.cos(phi) * sp.sin(theta),
            "n_y": -m * g * r * sp.sin(phi) * sp.sin(theta),
        },
        "latex": r"{}^b f_{ix} = -mr\omega^2 \sin\phi_i \sin\theta,\ "
        r"{}^b f_{iy} = mr\omega^2 \cos\phi_i \sin\theta,\ "
        r"{}^b f_{iz} = -mg - mr\omega^2 \cos\theta,\ "
        r"{}^b n_{ix} = -mgr \cos\phi_i \sin\theta,\ {}^b n_{iy} = -mgr \sin\phi_i \sin\theta",
    }
    ydd = sp.Symbol("yddot", real=True)
    f_az, f_bz = sp.symbols("f_az f_bz", real=True)
    foz = -m * g - m * r * omega**2 * sp.cos(theta)
    out["2"] = {
        "expr": {
            "lhs": M * ydd,
            "rhs": m * r * omega**2 * sp.sin(theta) - mu * (f_az + f_bz),
            "normal": M * g - foz,  # f_az + f_bz from the print's vertical balance
            "normal_symbols": (f_az, f_bz),
        },
        "latex": r"M\ddot{y} = f_{oy} - \mu(f_{az} + f_{bz}),\quad"
        r" f_{az} + f_{bz} - Mg + f_{oz} = 0",
    }
    out["4"] = {
        "expr": {"lhs": M * xdd, "rhs": F},
        "latex": r"M\ddot{\mathbf{x}} = \mathbf{R}\Sigma_i({}^b \mathbf{f}_i)",
    }
    out["5"] = {
        "expr": sp.zeros(3, 1),
        "latex": r"{}^b \boldsymbol{\omega} \times {}^b \mathbf{I}\, {}^b \boldsymbol{\omega}"
        r" = 0 \text{ for } \boldsymbol{\omega} = [0, 0, \dot\psi]^T",
    }
    NA, NB, NC = sp.symbols("f_az f_bz f_cz")
    out["6"] = {
        "expr": {"friction": None, "normal_factor": mu},
        "latex": r"{}^b f_{ax} + {}^b f_{bx} + {}^b f_{cx} = \mu({}^b f_{az} + {}^b f_{bz}"
        r" + {}^b f_{cz})",
    }
    out["7"] = {
        "expr": (mu * g * (M + 3 * m) / (m * r * (S3 * sp.sin(theta) - 2 * mu * sp.cos(theta))))
        ** half,
        "latex": r"\omega_{sl} = \left(\frac{\mu g(M + 3m)}{mr(\sqrt{3} \sin \theta - 2\mu"
        r" \cos \theta)} \right)^{1/2}",
    }
    out["8"] = {
        "expr": sp.atan(-S3 / (2 * mu)),
        "latex": r"\theta_{osl\min} = \tan^{-1}\left(-\frac{\sqrt{3}}{2\mu}\right)",
    }
    k = 2 * mu / S3
    out["9"] = {
        "expr": (k * g * (3 * m + M) / (2 * m * r * sp.sqrt(1 + k**2))) ** half,
        "latex": r"\omega_{sl\min} = \left(\frac{\left(\frac{2\mu}{\sqrt{3}}\right)g(3m+M)}"
        r"{2mr\left(\sqrt{1+\left(\frac{2\mu}{\sqrt{3}}\right)^2}\right)} \right)^{1/2}",
    }
    out["10"] = {
        "expr": (
            -g
            * H
            * (3 * m + M)
            / (m * r * (2 * sp.cos(theta) * (H + 3 * d2) + 3 * S3 * sp.sin(theta) * h_o))
        )
        ** half,
        "latex": r"\omega_{tip} = \left(\frac{-gH(3m+M)}{mr(2\cos\theta(H+3d_2)"
        r"+3\sqrt{3}\sin\theta h_o)} \right)^{1/2}",
    }
    out["11"] = {
        "expr": sp.atan(3 * S3 * h_o / (2 * (H + 3 * d2))),
        "latex": r"\theta_{tip\min} = \tan^{-1}\left(\frac{3\sqrt{3}h_o}{2(H+3d_2)}\right)",
    }
    out["12"] = {
        "expr": (
            (1 + 3 * a) ** -1
            * 2
            * H
            * (1 + 3 * a)
            * g
            * (3 * m + M)
            / (2 * m * r * ((3 * S3 * h_o) ** 2 + (2 * H * (1 + 3 * a)) ** 2) ** half)
        )
        ** half,
        "latex": r"\omega_{tip\min} = \left(\frac{(1+3a)^{-1}2H(1+3a)g(3m+M)}{2mr((3\sqrt{3}"
        r"h_o)^2 + (2H(1+3a))^2)^{1/2}} \right)^{1/2}",
    }
    out["13"] = {
        "expr": {
            "lhs": (S3 / (2 * mu)) ** 2 + 1,
            "rhs": (3 * S3 * h_o / (2 * H)) ** 2 + (1 + 3 * a) ** 2,
        },
        "latex": r"\left(\frac{\sqrt{3}}{2\mu}\right)^2 + 1 \geq \left(\frac{3\sqrt{3}h_o}"
        r"{2H}\right)^2 + (1+3a)^2",
    }
    out["14"] = {
        "expr": {
            "omega_sl": (2 * g * (3 + M / m) / (3 * r * (4 + a**2 * mu**-2) ** half)) ** half,
            "omega_tip": (g * (3 + M / m) / (3 * r)) ** half,
        },
        "latex": r"\omega_{sl} = \left(\frac{2g(3+M/m)}{3r(4+a^2\mu^{-2})^{1/2}} \right)^{1/2},"
        r" \quad \omega_{tip} = \left(\frac{g(3+M/m)}{3r} \right)^{1/2}",
    }
    out["15"] = {
        "expr": "implicit",  # theta_1 = f^{-1}(omega): theta_1 solves omega_sl(theta_1) = omega
        "latex": r"\theta_1 = f^{-1}(\omega)",
    }
    out["16-19"] = {
        "expr": {"v_factor": 1 / (M * omega), "x_factor": 1 / (M * omega**2)},
        "latex": r"v_{forward}(\theta') = \frac{1}{M\omega} \int_{\theta_1}^{\theta'}"
        r" (\ddot{x}_{forward}) d\theta,\quad x_{forward} = \frac{1}{M\omega^2}"
        r" \int_{\theta_1}^{\theta_2} v_{forward}(\theta') d\theta',\quad"
        r" v_{reverse}(\theta'') = \frac{1}{M\omega} \int_{\theta_2}^{\theta''} a d\theta'',"
        r"\quad x_{reverse} = \frac{1}{M\omega^2} \int_{\theta_2}^{\theta_3} v_x(\theta'')"
        r" d\theta''",
    }
    s1, s2, s3 = sp.sin(th1), sp.sin(th2), sp.sin(th3)
    c1, c2, c3 = sp.cos(th1), sp.cos(th2), sp.cos(th3)
    out["20"] = {
        "expr": 1
        / (2 * M * omega**2)
        * (
            -mu * g * (3 * m + M) * (th1 - th3) * (th1 - 2 * th2 + th3)
            + 2
            * m
            * r
            * omega**2
            * (
                -2 * mu * (c1 - 2 * c2 + c3 + (th1 - th2) * s1 - (th2 - th3) * s2)
                + S3 * ((-th1 + th2) * c1 - (th2 - th3) * c2 + s1 - s3)
            )
        ),
        "latex": r"x_{total} = \frac{1}{2M\omega^2} (-\mu g(3m+M)(\theta_1 - \theta_3)(\theta_1 -"
        r" 2\theta_2 + \theta_3) + 2mr\omega^2(-2\mu(\cos\theta_1 - 2\cos\theta_2 +"
        r" \cos\theta_3 + (\theta_1 - \theta_2)\sin\theta_1 - (\theta_2 - \theta_3)\sin\theta_2)"
        r" + \sqrt{3}((-\theta_1 + \theta_2)\cos\theta_1 - (\theta_2 - \theta_3)\cos\theta_2"
        r" + \sin\theta_1 - \sin\theta_3))",
    }
    out["21"] = {
        "expr": 1
        / (3 * I * omega**2)
        * (
            mu
            * H
            * (
                -g * (3 * m + M) * (th1 - th3) * (th1 - 2 * th2 + th3)
                - 6 * m * r * omega**2 * (c1 - 2 * c2 + c3 + (th1 - th2) * s1 - (th2 - th3) * s2)
            )
            - 3
            * m
            * r
            * omega**2
            * ((th1 - th2) * c1 + (th2 - th3) * c2 - s1 + s3)
            * (S3 * d1 + 3 * d2)
        ),
        "latex": r"\psi_{total} = \frac{1}{3I\omega^2} (\mu H(-g(3m+M)(\theta_1 - \theta_3)"
        r"(\theta_1 - 2\theta_2 + \theta_3) - 6mr\omega^2(\cos\theta_1 - 2\cos\theta_2 +"
        r" \cos\theta_3 + (\theta_1 - \theta_2)\sin\theta_1 - (\theta_2 - \theta_3)\sin\theta_2))"
        r" - 3mr\omega^2((\theta_1 - \theta_2)\cos\theta_1 + (\theta_2 - \theta_3)\cos\theta_2 -"
        r" \sin\theta_1 + \sin\theta_3)(\sqrt{3}d_1 + 3d_2))",
    }
    out["22"] = {
        "expr": {
            "f1": (th1, omega),
            "f2": (th1, th2, omega),
            "f3": (th2, th3, omega),
            "f4": (th1, th2, th3, omega),
        },  # fmt: skip
        "latex": r"f_1(\theta_1, \omega) = 0,\ f_2(\theta_1, \theta_2, \omega) = 0,\ "
        r"f_3(\theta_2, \theta_3, \omega) = 0,\ f_4(\theta_1, \theta_2, \theta_3, \omega) = 0",
    }
    return out


#: the adopted geometry, substituted into the printed forms before comparing
GEOMETRY = {d1: sp.sqrt(3) * d2}
GEOMETRY_D2 = {d2: a * H}
