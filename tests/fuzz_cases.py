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


def _study_cases() -> list[Case]:
    st = ["study", "s.toml", "--out", "res"]

    def case(cid, text, *words, files=None, argv=st, xfail=None):
        return Case(
            f"study-{cid}", argv, {"s.toml": text, **(files or {})}, words=words, xfail=xfail
        )

    head = '[study]\nname = "s"\n'
    space = '[space]\nbase = "paper"\nbounds = { r = ["1mm", "3mm"] }\n'
    out = []
    keyed = {
        ("study", "name"): ['""', '"a/b"', '".."', "3", '"x\\ny"'],
        ("study", "kind"): ['"pareto"', "1"],
        ("study", "seed"): ["-1", '"x"', "1.5", "99999999999"],
        ("front", "points"): ["2", "1000", '"ten"', "-3"],
        ("front", "refine"): ["-1", "1000"],
        ("front", "spacing"): ['"cubic"'],
        ("front", "hypervolume"): ['"area"'],
        ("front", "method"): ['"nsga"'],
        ("front", "reference"): [
            "{ resolution = 0 }",
            '{ resolution = "-1um" }',
            '{ speed = "1kg" }',
            "3",
        ],
        ("model", "delta_omega"): ["0", '"5mm"', '"-5rpm"', '"abc"', '"1/0"'],
        ("model", "margin"): ["1", "-0.1", '"x"', "nan"],
        ("solver", "multistart"): ["0", "100000"],
        ("solver", "multistart_warm"): ["0"],
        ("solver", "size_rule"): ['"square"'],
        ("executor", "kind"): ['"gpu"'],
        ("executor", "workers"): ["0", "100000"],
        ("executor", "address"): [
            '"not an address"',
            '"http://x:1"',
            '"tcp://h:99999"',
            '"tcp://evil.example:8786; rm"',
        ],
        ("objectives", "maximise"): ['"step"'],
    }
    for (table, key), vals in keyed.items():
        for v in vals:
            body = head if table != "study" else ""
            body += f"[{table}]\n" + (f"{key} = {v}\n")
            if table == "study":
                body += "" if key == "name" else 'name = "s"\n'
            out.append(case(f"{table}.{key}={v}", body + space, f"{table}.{key}"))
    sp_bad = {
        "base": ['"missing.toml"', '"nope/"'],
        "design": ['"missing.toml"'],
        "bounds": [
            '{ r = ["3mm", "1mm"] }',
            "{ q = [1, 2] }",
            "{}",
            '{ r = ["1kg", "2kg"] }',
            '{ r = "1mm" }',
        ],
        "fixed": ['{ r = "2kg" }', '{ mass_model = "x" }', "{ zz = 1 }", '{ mu = "1/0" }'],
    }
    for key, vals in sp_bad.items():
        for v in vals:
            body = head + "[space]\n" + ('base = "paper"\n' if key != "base" else "")
            body += f"{key} = {v}\n"
            if key != "bounds":
                body += 'bounds = { r = ["1mm", "3mm"] }\n'
            out.append(case(f"space.{key}={v}", body, "s.toml"))
    out += [
        case(
            "space-base-bad-file",
            head + '[space]\nbase = "sp.toml"\n',
            "space.base",
            files={"sp.toml": "[bounds]\nr = [4, 2]\n"},
        ),
        case(
            "space-design-bad-file",
            head + space.replace("]\n", ']\ndesign = "d.toml"\n', 1),
            "space.design",
            files={"d.toml": "[design]\nr = -1\n"},
        ),
        case("sweep-unknown", head + space + '[sweep]\nparameter = "q"\nvalues = [1]\n', "sweep"),
        case("sweep-empty", head + space + '[sweep]\nparameter = "mu"\nvalues = []\n', "sweep"),
        case(
            "sweep-bad-value", head + space + '[sweep]\nparameter = "mu"\nvalues = [-1]\n', "sweep"
        ),
        case(
            "sweep-only-free",
            head + space + '[sweep]\nparameter = "r"\nvalues = ["2mm"]\n',
            "no free variable",
        ),
        case(
            "too-many-solves",
            head + space + "[front]\npoints = 500\nrefine = 100\nrefine_points = 100\n",
            "at most 5000",
        ),
        case(
            "baseline-with-sweep",
            '[study]\nname = "b"\nkind = "baseline"\n[sweep]\nparameter = "mu"\nvalues = [0.4]\n',
            "sweep",
        ),
        case(
            "baseline-design-missing",
            '[study]\nname = "b"\nkind = "baseline"\n[baseline]\ndesign = "none.toml"\n',
            "baseline.design",
        ),
        case(
            "baseline-omega",
            '[study]\nname = "b"\nkind = "baseline"\n'
            '[baseline]\nomega_min = "3000rpm"\nomega_max = "2000rpm"\n',
            "omega_min",
        ),
        case(
            "baseline-points",
            '[study]\nname = "b"\nkind = "baseline"\n[baseline]\npoints = 1\n',
            "baseline.points",
        ),
        case("front-with-baseline", head + space + '[baseline]\ndesign = "paper"\n', "baseline"),
        case("unknown-table", head + space + "[extra]\nx = 1\n", "extra"),
        case("not-toml", "[study\nname=", "not valid TOML"),
        case("empty", "", "study"),
        case("no-study-table", space, "study"),
        case(
            "file-address-unconfirmed",
            head + space + '[executor]\nkind = "dask"\naddress = "tcp://127.0.0.1:1"\n',
            "executor.address",
            "--address",
        ),
    ]
    out.append(Case("study-missing", st, {}, words=("s.toml", "no such file")))
    out.append(Case("study-is-folder", st, {"s.toml": DIR}, words=("s.toml",)))
    return out


def _plan_cases() -> list[Case]:
    pl = ["plan", "plan.toml", "--no-simulate"]
    seg = {
        "kind": ['"jump"', "1"],
        "distance": ['"-25um"', "0", '"25kg"', '"abc"', '"1/0"'],
        "direction": ['"nan"', '"inf"', '"5mm"'],
        "step": ['"-5um"', "0", '"5kg"', '"1e-30um"'],
        "steps": ["0", "-1", "1.5", "200000", '"x"'],
        "stpe": ['"5um"'],
    }
    out = []
    for key, vals in seg.items():
        for v in vals:
            text = PLAN
            if key in ("distance", "direction", "step", "kind"):
                text = "\n".join(
                    f"{key} = {v}" if ln.startswith(f"{key} =") else ln for ln in PLAN.split("\n")
                )
            elif key == "steps":
                text = PLAN.replace('step = "5um"', f"steps = {v}")
            else:
                text = PLAN + f"{key} = {v}\n"
            out.append(Case(f"plan-seg-{key}={v}", pl, {"plan.toml": text}, words=("plan.toml",)))
    rot = '[plan]\nname = "p"\n[[segments]]\nkind = "rotate"\nangle = {}\nsteps = 5\n'
    for v in ('"1e308rad"', "0", '"1mm"', '"nan"', '"abc"', '"-1e308rad"'):
        out.append(
            Case(
                f"plan-rotate-angle={v}",
                pl,
                {"plan.toml": rot.replace("{}", v)},
                words=("plan.toml",),
            )
        )
    head = {
        "margin": ["1", "-0.1", '"x"'],
        "delta_omega": ["0", '"5mm"'],
        "pause": ['"-1s"', '"1kg"'],
        "frame": ['"galactic"'],
        "start": ["3", '{ x = "1kg" }'],
        "nme": ['"x"'],
    }
    for key, vals in head.items():
        for v in vals:
            text = PLAN.replace('name = "p"', f'name = "p"\n{key} = {v}')
            out.append(Case(f"plan-head-{key}={v}", pl, {"plan.toml": text}, words=("plan.toml",)))
    for cid, text in (
        ("no-segments", '[plan]\nname = "p"\n'),
        ("empty-segments", "segments = []\n"),
        ("sim-motor", PLAN + '[simulation]\nmotor = "steam"\n'),
        ("not-toml", "[[segments]\nkind"),
        ("many-steps", PLAN.replace("25um", "1m")),  # 200,000 steps of 5 um
    ):
        out.append(Case(f"plan-{cid}", pl, {"plan.toml": text}, words=("plan.toml",)))
    out.append(Case("plan-missing", pl, {}, words=("plan.toml", "no such file")))
    return out


def _result_cases() -> list[Case]:
    rep = ["report", "-o", "r.pdf", "--result", "res.json"]
    out = []
    for cid, text in (
        ("list", "[]"),
        ("empty-object", "{}"),
        ("string", '"hello"'),
        ("null", "null"),
        ("number", "3"),
        ("design-number", '{"design": 3}'),
        ("design-list", '{"design": [1, 2]}'),
        ("design-bad-value", '{"design": {"r": "x"}}'),
        ("design-negative", '{"design": {"r": -1}}'),
        ("design-unknown", '{"design": {"zz": 1}}'),
        ("design-null", '{"design": {"r": null}}'),
        ("settings-bad", '{"design": {"r": 0.002}, "settings": {"margin": "x"}}'),
        ("settings-list", '{"design": {"r": 0.002}, "settings": [1]}'),
        ("extra-bad", '{"design": {"r": 0.002}, "design_extra": {"mass_model": "zz"}}'),
        ("not-json", "{design"),
        ("nan", '{"design": {"r": NaN}}'),
    ):
        out.append(Case(f"result-{cid}", rep, {"res.json": text}, words=("res.json",)))
    out.append(Case("result-missing", rep, {}, words=("res.json",)))
    out.append(Case("result-binary", rep, {"res.json": b"\xff\xfe"}, words=("res.json",)))
    return out


def _option_cases() -> list[Case]:
    c = []

    def add(cid, argv, *words, files=None, codes=(2,), xfail=None):
        c.append(Case(cid, argv, files or {}, codes=codes, words=words, xfail=xfail))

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
        add(f"optimise-{cid}", [*opt, *extra], word)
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


def _folder_cases() -> list[Case]:
    st = ["study", "s.toml", "--out", "res"]
    base = {"s.toml": STUDY}
    return [
        Case("folder-out-is-file", st, {**base, "res": "x"}, words=("res",)),
        Case("folder-points-is-file", st, {**base, "res/points": "x"}, words=("points",)),
        Case(
            "folder-point-is-dir",
            st,
            {**base, "res/points/0123456789abcdef.json": DIR},
            words=("0123456789abcdef",),
        ),
        Case("folder-foreign-files", st, {**base, "res/thesis.tex": "x"}, words=("thesis.tex",)),
        Case("folder-output-is-dir", st, {**base, "res/front.csv": DIR}, words=("front.csv",)),
        Case(
            "folder-parent-is-file",
            ["study", "s.toml", "--out", "f/res"],
            {**base, "f": "x"},
            words=("f",),
        ),
        Case("folder-lock-is-dir", st, {**base, "res/.vibro-design.lock": DIR}, words=("res",)),
        Case(
            "study-output-key-is-file",
            ["study", "s2.toml"],
            {"s2.toml": STUDY.replace('name = "s"', 'name = "s"\noutput = "o"'), "o": "x"},
            words=("o",),
        ),
    ]


def _write_failure_cases() -> list[Case]:
    sim = ["simulate", "--omega", "2200rpm", "--duration", "10ms"]
    return [
        Case(
            "write-simulate-out-is-dir", [*sim, "--out", "t.csv"], {"t.csv": DIR}, words=("t.csv",)
        ),
        Case(
            "write-simulate-plot-is-dir",
            [*sim, "--plot", "p.png"],
            {"p.png": DIR},
            words=("p.png",),
        ),
        Case(
            "write-optimise-out-is-dir",
            ["optimise", "--multistart", "1", "--out", "b.toml"],
            {"b.toml": DIR},
            words=("b.toml",),
        ),
        Case(
            "write-report-out-is-dir", ["report", "-o", "r.pdf"], {"r.pdf": DIR}, words=("r.pdf",)
        ),
        Case(
            "write-plan-out-is-file",
            ["plan", "plan.toml", "--no-simulate", "--out", "o"],
            {"plan.toml": PLAN, "o": "x"},
            words=("o",),
        ),
        Case(
            "write-plan-out-file-inside-is-dir",
            ["plan", "plan.toml", "--no-simulate", "--out", "o"],
            {"plan.toml": PLAN, "o/schedule.csv": DIR},
            words=("schedule.csv",),
        ),
    ]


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
        + _study_cases()
        + _plan_cases()
        + _result_cases()
        + _option_cases()
        + _folder_cases()
        + _write_failure_cases()
    )
    ids = [c.id for c in cases]
    dup = {i for i in ids if ids.count(i) > 1}
    assert not dup, dup
    return cases
