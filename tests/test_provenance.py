"""Figures are reproducible files: the same figure is the same bytes, and says where it came
from (provenance.write_figure, used by every command that writes a figure)."""

import subprocess
import sys

import pytest
from matplotlib.figure import Figure

from vibro_design.provenance import figure_metadata, write_figure


def _figure():
    fig = Figure(figsize=(3, 2))
    ax = fig.subplots()
    ax.plot([0, 1, 2], [0, 1, 4], label="x^2")
    ax.set_xlabel("t [s]")
    ax.legend()
    return fig


@pytest.mark.parametrize("fmt", ["svg", "pdf", "png"])
def test_the_same_figure_is_the_same_bytes(tmp_path, fmt, monkeypatch):
    # matplotlib stamps SVG and PDF with the time (SOURCE_DATE_EPOCH where set: here a
    # different "time" for each write) and salts SVG ids at random unless told otherwise
    paths = [tmp_path / f"a{i}.{fmt}" for i in range(2)]
    for i, p in enumerate(paths):
        monkeypatch.setenv("SOURCE_DATE_EPOCH", str(1_000_000_000 + 86_400 * i))
        write_figure(_figure(), p, fmt, "paper (Table 2)", "a title", dpi=72)
    assert paths[0].read_bytes() == paths[1].read_bytes()


def test_the_metadata_names_the_design_and_no_date():
    for fmt in ("svg", "pdf"):
        meta = figure_metadata(fmt, "paper (Table 2)", "t")
        assert "paper (Table 2)" in meta["Creator"]
        assert meta.get("Date", meta.get("CreationDate", "missing")) is None
    assert "paper (Table 2)" in figure_metadata("png", "paper (Table 2)")["Software"]


def test_simulate_plot_is_byte_stable(tmp_path):
    # the same command in two folders (the command line is recorded, so the names match)
    outs = []
    for d in ("x", "y"):
        (tmp_path / d).mkdir()
        proc = subprocess.run(
            [sys.executable, "-m", "vibro_design", "simulate", "--omega", "2300rpm",
             "--duration", "0.05s", "--plot", "trace.svg"],
            cwd=tmp_path / d, capture_output=True, text=True, timeout=120,
        )  # fmt: skip
        assert proc.returncode == 0, proc.stderr
        outs.append((tmp_path / d / "trace.svg").read_bytes())
    assert outs[0] == outs[1]
    assert b"vibro-design simulate --omega 2300rpm" in outs[0]
