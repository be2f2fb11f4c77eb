"""Shared pieces of the fuzz table (tests/fuzz_cases.py): a case, the files it uses."""

from __future__ import annotations

from dataclasses import dataclass, field

#: a file content that stands for a folder of that name
DIR = object()


@dataclass
class Case:
    id: str
    argv: list[str]
    files: dict = field(default_factory=dict)
    codes: tuple[int, ...] = (2,)
    words: tuple[str, ...] = ()  #: each must appear in the one stderr line
    xfail: str | None = None  #: reason (the owner of the fix) when it is known to fail


PLAN = """[plan]
name = "p"
[[segments]]
kind = "translate"
distance = "25um"
direction = "0deg"
step = "5um"
"""

STUDY = """[study]
name = "s"
[space]
base = "paper"
bounds = { r = ["1mm", "3mm"] }
[front]
points = 3
"""

SPACE = """[bounds]
r = ["2mm", "4mm"]
[fixed]
m = "1g"
[constraints]
size_rule = "side"
"""

#: every command, as run with a valid design (the case adds the bad input)
COMMANDS = {
    "range": ["range"],
    "cycle": ["cycle", "--omega", "2200rpm"],
    "inverse": ["inverse", "--step", "5um"],
    "derive": ["derive"],
    "optimise": ["optimise", "--multistart", "1"],
    "simulate": ["simulate", "--omega", "2200rpm", "--duration", "10ms"],
    "plan": ["plan", "plan.toml", "--no-simulate"],
    "report": ["report", "-o", "r.pdf"],
    "study": ["study", "s.toml", "--out", "res"],
}
FILES = {"plan": {"plan.toml": PLAN}, "study": {"s.toml": STUDY}}

#: bad values of each design parameter, as text (for --set and for strings in files)
BAD_TEXT = {
    "r": [
        "-1mm",
        "0",
        "0mm",
        "nan",
        "inf",
        "-inf",
        "1e999",
        "abc",
        "1/0",
        "",
        "2parsecs",
        "2kg",
        "2rpm",
        "mm",
        "2 m m",
        "--1",
        "1e-400",
    ],
    "l": ["-5cm", "0", "nan", "inf", "abc", "1/0", "", "5kg", "5deg"],
    "h_o": ["-4mm", "0", "nan", "-inf", "abc", "0/0", "", "4g", "4rad/s"],
    "m": ["-1g", "0", "nan", "inf", "1e999", "abc", "1/0", "", "2mm", "g"],
    "M": ["-30g", "0", "nan", "-inf", "abc", "0/0", "", "30mm", "30Hz"],
    "a": ["-0.1", "0.5", "0.34", "nan", "inf", "abc", "1/0", "0/0", "", "2mm", "1/-3"],
    "mu": ["0", "-0.5", "nan", "inf", "-inf", "abc", "1/0", "0/0", "", "2mm", "1e999", "0/1"],
    "I": ["-1", "0", "nan", "inf", "abc", "2mm", "1/0"],
    "omega_motor_max": ["0", "-1rpm", "nan", "inf", "2mm", "abc", "1/0"],
    "g": ["0", "-9.81", "nan", "abc", "2mm", "inf"],
    "mass_model": ["magic", "", "PAPER", "1"],
}
#: bad TOML values of each design parameter in a design file (raw TOML)
BAD_TOML = ["-1", "0", "nan", "inf", "true", "[1, 2]", "{ x = 1 }", '"abc"', '"1/0"']
BAD_TOML_CHOICE = ["1", "true", '"magic"', "[1]"]
