"""The table of bad inputs of tests/test_fuzz.py: every command, every file kind.

Most cases are generated from a table of field x bad value (the design parameters through
``--set``, a design file, a space file's tables, a study file's keys, a plan file's keys);
the rest are picked by hand (options of each command, file structures, JSON of the wrong
shape, results folders in a bad state, writes that fail, extreme magnitudes).

A case is a command line run in an empty working folder that holds only the case's files.
Every case must end with exit status 2 (bad input) or 3 (outside the model's validity),
exactly one line on stderr naming the input, no traceback, and the working folder unchanged.
"""

from __future__ import annotations

from fuzz_common import (  # noqa: F401 (DIR: for tests/test_fuzz.py)
    BAD_TEXT,
    BAD_TOML,
    BAD_TOML_CHOICE,
    COMMANDS,
    DIR,
    FILES,
    SPACE,
    STUDY,
    Case,
)
from fuzz_files import (
    folder_cases,
    plan_cases,
    result_cases,
    study_cases,
    write_failure_cases,
)


def _set_cases() -> list[Case]:
    out = [
        Case(f"set-{k}={v or 'empty'}", ["range", "--set", f"{k}={v}"], words=(f"--set {k}",))
        for k, vals in BAD_TEXT.items()
        for v in vals
    ]
    # one bad --set on every command (the same message whatever the command)
    for cmd, argv in COMMANDS.items():
        if cmd == "range":
            continue  # the table above
        for item, word in (
            ("mu=1/0", "--set mu"),
            ("r=-2mm", "--set r"),
            ("q=1", "unknown parameter 'q'"),
            ("r", "expected NAME=VALUE"),
        ):
            out.append(
                Case(f"{cmd}-set-{item}", [*argv, "--set", item], FILES.get(cmd, {}), words=(word,))
            )
    out.append(Case("set-twice", ["range", "--set", "r=2mm", "--set", "r=3mm"], words=("twice",)))
    return out


def _design_file_cases() -> list[Case]:
    out = []
    for k in BAD_TEXT:
        vals = BAD_TOML_CHOICE if k == "mass_model" else BAD_TOML
        vals = [v for v in vals if not (k == "a" and v == "0")]  # a = 0 is a design
        for v in vals:
            out.append(
                Case(
                    f"design-file-{k}={v}",
                    ["cycle", "--omega", "2200rpm", "--design", "d.toml"],
                    {"d.toml": f"[design]\n{k} = {v}\n"},
                    words=("d.toml", k),
                )
            )
    cyc = ["cycle", "--omega", "2200rpm", "--design", "d.toml"]
    for cid, text, word in (
        ("empty", "", "empty file"),
        ("not-toml", "[design\nr = ", "not valid TOML"),
        ("unknown-table", "[desing]\nr = 1\n", "unknown table"),
        ("design-not-table", "design = 3\n", "design"),
        ("unknown-preset", '[design]\npreset = "nope"\n', "unknown preset"),
        ("unknown-key", "[design]\nwidth = 3\n", "unknown parameter 'width'"),
        ("nested-table", "[design]\n[design.r]\nx = 1\n", "must be a value"),
        ("binary", b"\xff\xfe\x00garbage", "d.toml"),
        ("dup-key", "[design]\nr = 1\nr = 2\n", "not valid TOML"),
    ):
        out.append(Case(f"design-file-{cid}", cyc, {"d.toml": text}, words=(word,)))
    out.append(Case("design-file-missing", cyc, {}, words=("d.toml", "no such file")))
    out.append(Case("design-file-is-folder", cyc, {"d.toml": DIR}, words=("d.toml",)))
    return out


def _space_cases() -> list[Case]:
    opt = ["optimise", "--multistart", "1", "--space", "sp.toml"]
    out = []
    bounds_bad = {
        "r": [
            '["4mm", "2mm"]',
            '["-1mm", "2mm"]',
            '["abc", "2mm"]',
            '["2mm"]',
            '"2mm"',
            "[nan, 0.004]",
            '["2kg", "4kg"]',
            '["1/0", "2mm"]',
            "[0, 1e999]",
        ],
        "M": ['["60g", "20g"]', "[0, 0.06]", '["20mm", "60mm"]', "[true, false]"],
        "a": ["[-0.1, 0.1]", "[0, 0.5]", '["x", 0.1]', "[0.2, 0.1]"],
        "mu": ["[0, 0.8]", "[0.8, 0.3]", '["1/0", 0.8]', "[0.3, inf]"],
        "l": ['["6cm", "3cm"]', '["3cm", "6kg"]'],
        "h_o": ['["8mm", "3mm"]', "[-1, 1]"],
        "m": ['["2g", "1g"]'],
        "I": ["[1e-6, 1e-5]"],
        "q": ["[1, 2]"],
    }
    for k, vals in bounds_bad.items():
        for v in vals:
            text = f"[bounds]\n{k} = {v}\n"
            out.append(Case(f"space-bounds-{k}={v}", opt, {"sp.toml": text}, words=("sp.toml",)))
    fixed_bad = {
        "m": ['"-1g"', '"abc"', "0", '"1/0"'],
        "mass_model": ['"magic"', "1"],
        "omega_motor_max": ["0", '"5mm"'],
        "g": ["-9.81"],
        "zeta": ["1"],
    }
    for k, vals in fixed_bad.items():
        for v in vals:
            text = SPACE.replace('m = "1g"', f"{k} = {v}")
            out.append(Case(f"space-fixed-{k}={v}", opt, {"sp.toml": text}, words=("sp.toml",)))
    cons_bad = {
        "size_rule": ['"square"', "1"],
        "max_side": ['"abc"', "-1", '"5kg"', "0", "true"],
        "max_area": ['"5cm"', "-1"],
        "motor_length": ['"-14mm"', "nan"],
        "motor_diameter": ["0", '"4g"'],
        "base_clearance": ["-1", '"1/0"'],
        "ground_clearance": ['"x"'],
        "colour": ['"red"'],
    }
    for k, vals in cons_bad.items():
        for v in vals:
            text = SPACE.replace('size_rule = "side"', f"{k} = {v}")
            out.append(Case(f"space-cons-{k}={v}", opt, {"sp.toml": text}, words=("sp.toml",)))
    for cid, text in (
        ("bounds-not-table", "bounds = 3\n"),
        ("unknown-table", "[bunds]\nr = [1, 2]\n"),
        ("not-toml", "[bounds\n"),
        ("free-and-fixed", '[bounds]\nr = ["2mm", "4mm"]\n[fixed]\nr = "3mm"\n'),
        ("no-free", '[fixed]\nr = "3mm"\n'),
    ):
        out.append(Case(f"space-{cid}", opt, {"sp.toml": text}))
    out.append(Case("space-missing", opt, {}, words=("sp.toml", "no such file")))
    return out


def _add(c, cid, argv, *words, files=None, codes=(2,), xfail=None):
    c.append(Case(cid, argv, files or {}, codes=codes, words=words, xfail=xfail))


def _option_cases() -> list[Case]:
    """The options of every command, bad."""
    return _model_options() + _optimise_options() + _run_options()


def _model_options() -> list[Case]:
    c = []

    def add(*a, **k):
        _add(c, *a, **k)

    for v in ("0", "-2200rpm", "nan", "inf", "abc", "5mm", "1/0", ""):
        add(f"cycle-omega={v}", ["cycle", "--omega", v], "--omega")
    add("cycle-direction", ["cycle", "--omega", "2200rpm", "--direction", "45"], "--direction")
    add("cycle-mode", ["cycle", "--omega", "2200rpm", "--mode", "spin"], "--mode")
    add("cycle-tipping", ["cycle", "--omega", "2600rpm"], "tipping", codes=(3,))
    add(
        "cycle-rotation-direction",
        ["cycle", "--omega", "2e3rpm", "--mode", "rotation", "--direction", "120"],
        "--direction",
    )
    for v in ("0", "-5um", "nan", "abc", "5kg", "1m"):
        add(f"inverse-step={v}", ["inverse", "--step", v], "step")
    add("inverse-both", ["inverse", "--step", "5um", "--rotation", "0.2mrad"], "exactly one")
    add("inverse-neither", ["inverse"], "exactly one")
    add("inverse-rotation-huge", ["inverse", "--rotation", "1rad"], "rotation")
    for opt in ("--margin",):
        for v in ("1", "-0.1", "nan", "abc", "inf"):
            add(f"range{opt}={v}", ["range", opt, v], opt)
    for v in ("0", "-5rpm", "5mm", "nan", "abc"):
        add(f"range-delta-omega={v}", ["range", "--delta-omega", v], "--delta-omega")
    add("derive-equation", ["derive", "--equation", "99"], "--equation")
    return c


def _optimise_options() -> list[Case]:
    c = []
    opt = ["optimise", "--multistart", "1"]
    for cid, extra, word in (
        ("multistart-0", ["--multistart", "0"], "--multistart"),
        ("multistart-huge", ["--multistart", "1000000"], "--multistart"),
        ("multistart-abc", ["--multistart", "abc"], "--multistart"),
        ("seed-negative", ["--seed", "-1"], "--seed"),
        ("seed-huge", ["--seed", "99999999999999999999999"], "--seed"),
        ("objective", ["--objective", "beauty"], "--objective"),
        ("bound-form", ["--bound", "mu"], "--bound"),
        ("bound-form2", ["--bound", "mu=0.2"], "--bound"),
        ("bound-unknown", ["--bound", "q=1:2"], "--bound"),
        ("bound-not-variable", ["--bound", "g=1:2"], "--bound"),
        ("bound-reversed", ["--bound", "mu=0.6:0.2"], "mu"),
        ("bound-tiny", ["--bound", "mu=1e-300:1e-299"], "mu"),
        ("bound-zero", ["--bound", "r=0:2mm"], "r"),
        ("bound-div0", ["--bound", "mu=1/0:1"], "mu"),
        ("bound-and-set", ["--bound", "mu=0.2:0.6", "--set", "mu=0.3"], "--bound"),
        ("min-speed", ["--min-speed", "-1mm/s"], "--min-speed"),
        ("min-speed-unit", ["--min-speed", "1mm"], "--min-speed"),
        ("max-resolution", ["--max-resolution", "abc"], "--max-resolution"),
        ("max-resolution-neg", ["--max-resolution", "-1um"], "--max-resolution"),
        ("min-step", ["--min-step", "nan"], "--min-step"),
        ("out-suffix", ["--out", "best.txt"], "--out"),
        ("out-no-folder", ["--out", "nowhere/best.toml"], "--out"),
        ("margin", ["--margin", "2"], "--margin"),
        ("delta-omega", ["--delta-omega", "0"], "--delta-omega"),
        ("size-rule", ["--size-rule", "round"], "--size-rule"),
    ):
        _add(c, f"optimise-{cid}", [*opt, *extra], word)
    return c


def _run_options() -> list[Case]:
    c = []

    def add(*a, **k):
        _add(c, *a, **k)

    sim = ["simulate", "--omega", "2200rpm", "--duration", "10ms"]
    for cid, extra, word in (
        ("duration-0", ["--duration", "0"], "--duration"),
        ("duration-neg", ["--duration", "-1s"], "--duration"),
        ("duration-huge", ["--duration", "1000s"], "--duration"),
        ("duration-abc", ["--duration", "abc"], "--duration"),
        ("duration-unit", ["--duration", "5mm"], "--duration"),
        ("direction-nan", ["--direction", "nan"], "--direction"),
        ("direction-inf", ["--direction", "inf"], "--direction"),
        ("direction-45", ["--direction", "45"], "--direction"),
        ("direction-abc", ["--direction", "abc"], "--direction"),
        ("mode", ["--mode", "hover"], "--mode"),
        ("phase-abc", ["--phase", "abc"], "--phase"),
        ("phase-two", ["--phase", "1,2"], "--phase"),
        ("phase-nan", ["--phase", "nan"], "--phase"),
        ("voltage-neg", ["--voltage", "-1"], "--voltage"),
        ("omega-and-voltage", ["--voltage", "1.3"], "--voltage"),
        ("omega-over-motor", ["--omega", "20000rpm"], "--omega"),
        ("omega-two", ["--omega", "1rpm,2rpm"], "--omega"),
        ("on-event", ["--on-event", "explode"], "--on-event"),
        ("out-suffix", ["--out", "t.txt"], "--out"),
        ("out-no-folder", ["--out", "nowhere/t.csv"], "--out"),
        ("plot-suffix", ["--plot", "p.jpg"], "--plot"),
    ):
        add(f"simulate-{cid}", [*sim, *extra], word)
    add(
        "simulate-custom-one",
        ["simulate", "--mode", "custom", "--omega", "2200rpm", "--duration", "10ms"],
        "--omega",
    )
    add(
        "simulate-tipping",
        ["simulate", "--omega", "2600rpm", "--duration", "50ms"],
        "tipping",
        codes=(3,),
    )
    rep = ["report", "-o", "r.pdf"]
    add("report-suffix", ["report", "-o", "r.txt"], "-o")
    add("report-no-folder", ["report", "-o", "nowhere/r.pdf"], "-o")
    add("report-study-missing", [*rep, "--study", "nothing"], "--study")
    add("report-study-not-results", [*rep, "--study", "."], "--study")
    add(
        "report-result-and-optimise",
        [*rep, "--result", "x.json", "--optimise", "speed"],
        "--result",
    )
    add("report-margin", [*rep, "--margin", "1"], "--margin")
    st = ["study", "s.toml", "--out", "res"]
    sfiles = {"s.toml": STUDY}
    for cid, extra, word in (
        ("workers-0", ["--workers", "0"], "--workers"),
        ("workers-abc", ["--workers", "abc"], "--workers"),
        ("workers-huge", ["--executor", "processes", "--workers", "100000"], "--workers"),
        ("executor", ["--executor", "gpu"], "--executor"),
        ("address-bad", ["--address", "not an address"], "--address"),
        ("address-port", ["--address", "tcp://127.0.0.1:0"], "--address"),
        (
            "address-serial",
            ["--executor", "serial", "--address", "tcp://127.0.0.1:8786"],
            "--address",
        ),
        ("figure", ["--figure", "gif"], "--figure"),
        ("set-name", ["--set", "name=x"], "unknown parameter 'name'"),
    ):
        add(f"study-opt-{cid}", [*st, *extra], word, files=sfiles)
    add("unknown-command", ["levitate"], "levitate")
    add("unknown-option", ["range", "--colour", "red"], "--colour")
    add("missing-value", ["range", "--set"], "--set")
    return c


def extreme_cases() -> list[Case]:
    """Extreme magnitudes and low friction: valid designs on which the model must answer
    (exit 0, or 2/3 with one line), never crash (the kernel's design domain and the model
    for every mu > 0). Not counted among the bad inputs."""
    out = []
    for item in (
        "M=1e300",
        "r=1e-300",
        "M=1e-300kg",
        "mu=0.01",
        "mu=1e-4",
        "mu=2",
        "r=1e300",
        "l=1e-300",
        "m=1e300",
        "h_o=1e300",
        "a=0",
    ):
        for cmd in ("range", "cycle", "inverse", "simulate"):
            out.append(
                Case(
                    f"extreme-{cmd}-{item}",
                    [*COMMANDS[cmd], "--set", item],
                    codes=(0, 2, 3),
                )
            )
    return out


def all_cases() -> list[Case]:
    cases = (
        _set_cases()
        + _design_file_cases()
        + _space_cases()
        + study_cases()
        + plan_cases()
        + result_cases()
        + _option_cases()
        + folder_cases()
        + write_failure_cases()
    )
    ids = [c.id for c in cases]
    dup = {i for i in ids if ids.count(i) > 1}
    assert not dup, dup
    return cases
