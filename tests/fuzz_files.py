"""Bad input files for tests/test_fuzz.py: study files, plan files, optimisation results,
results folders in a bad state, and writes that fail (see tests/fuzz_cases.py)."""

from __future__ import annotations

from fuzz_common import DIR, PLAN, STUDY, Case

_ST = ["study", "s.toml", "--out", "res"]
_HEAD = '[study]\nname = "s"\n'
_SPACE = '[space]\nbase = "paper"\nbounds = { r = ["1mm", "3mm"] }\n'


def _case(cid, text, *words, files=None, argv=_ST, xfail=None):
    return Case(f"study-{cid}", argv, {"s.toml": text, **(files or {})}, words=words, xfail=xfail)


def study_cases() -> list[Case]:
    """Study files: every key x bad values, the space's keys, hand-picked structures."""
    return _study_keys() + _study_space() + _study_hand()


def _study_keys() -> list[Case]:
    head, space = _HEAD, _SPACE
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
            out.append(_case(f"{table}.{key}={v}", body + space, f"{table}.{key}"))
    return out


def _study_space() -> list[Case]:
    out = []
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
            body = _HEAD + "[space]\n" + ('base = "paper"\n' if key != "base" else "")
            body += f"{key} = {v}\n"
            if key != "bounds":
                body += 'bounds = { r = ["1mm", "3mm"] }\n'
            out.append(_case(f"space.{key}={v}", body, "s.toml"))
    return out


def _study_hand() -> list[Case]:
    head, space, case, st = _HEAD, _SPACE, _case, _ST
    out = [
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


def plan_cases() -> list[Case]:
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


def result_cases() -> list[Case]:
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


def folder_cases() -> list[Case]:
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


def write_failure_cases() -> list[Case]:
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
