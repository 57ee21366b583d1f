"""REPRODUCTION.md against the code: its closed-form rows are re-derived here, and the figure
command regenerates every figure (at reduced duration) with the panels it should have."""

import json
import pathlib
import re

import pytest

import quadsim

pytest.importorskip("matplotlib")
from quadsim import paper  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[2]
DOC = (ROOT / "REPRODUCTION.md").read_text()
SCENARIO = ROOT / "scenarios" / "paper" / "fig11_elastic_complete.toml"

# Panels of each figure, as the paper draws them (and the three figures it lacks).
PANELS = {"fig08": 2, "fig09": 4, "fig10": 4, "fig11": 1, "fig12": 1, "fig13": 1, "fig14": 1, "fig15": 4, "fig16": 2,
          "fig17": 1, "fig18": 1, "fig19": 1, "fig20": 1, "spectrum": 1, "blade_modes": 2, "southwell": 1}


def row(claim: str) -> str:
    """The text of claim `claim`'s row of the claims table."""
    m = re.search(rf"^\| {claim} \|.*$", DOC, re.MULTILINE)
    assert m, f"REPRODUCTION.md has no row {claim}"
    return m.group(0)


def test_the_closed_form_rows_agree_with_the_code():
    s = quadsim.Scenario.from_file(SCENARIO)
    eq5 = quadsim.blade_analysis(s)
    eq6 = quadsim.blade_analysis(s.replace(**{"vehicle.flap_damper_rule": "eq6"}))
    c = eq5["cantilever"]
    assert f"b_n = {eq5['hinge_spring']:.4f} N m/rad" in row("C1")
    assert f"c_n = {eq6['hinge_damper'] * 1e5:.2f}e-5 N m s/rad" in row("C2")
    assert f"ζ = {c['damping_ratios'][0]:.2f} and {c['damping_ratios'][1]:.2f}" in row("C2")
    r3 = row("C3")
    assert f"{c['tip_load_ratio']:.3f}× (tip load)" in r3
    assert f"{c['uniform_load_ratio']:.3f}× (uniform load)" in r3
    d, k = c["discrete_frequencies"], c["continuous_frequencies"]
    assert f"{d[0]:.1f} and {d[1]:.1f} rad/s against {k[0]:.1f} and {k[1]:.1f}" in r3
    assert f"(ratios {d[0] / k[0]:.3f}, {d[1] / k[1]:.3f})" in r3
    n = paper.closed_form_numbers(ROOT / "scenarios" / "paper")
    assert f"CDM_0 / CM_max = {n['cdm0_over_cm_max']:.3f}" in row("C4")
    assert f"Ω0 = {n['hover_speed']:.2f} rad/s" in row("C5")
    sw = eq5["southwell"]
    assert f"ω₀ = {sw['omega0']:.1f} rad/s, K = {sw['K']:.3f}" in DOC


def test_every_committed_figure_is_embedded_and_small():
    figures = sorted((ROOT / "docs" / "paper").glob("*.png"))
    assert {f.stem for f in figures} == set(PANELS)
    for f in figures:
        assert f"(docs/paper/{f.name})" in DOC, f"{f.name} is not embedded in REPRODUCTION.md"
        assert f.stat().st_size < 200_000, f"{f.name} is {f.stat().st_size} bytes"


def test_the_command_regenerates_every_figure_with_its_panels_and_finite_data(tmp_path):
    paths = paper.regenerate(tmp_path, jobs=2, max_duration=1.0, scenarios=ROOT / "scenarios" / "paper")
    assert set(paths) == set(PANELS)
    manifest = json.loads((tmp_path / "figures.json").read_text())
    for name, panels in PANELS.items():
        assert paths[name].is_file() and paths[name].stat().st_size < 200_000
        assert len(manifest[name]) == panels, f"{name}: {len(manifest[name])} panels"
        for p in manifest[name]:
            assert p["lines"] >= 1 and p["points"] >= 2, f"{name}: an empty panel {p}"
            assert p["finite"], f"{name}: non-finite data in {p['title']!r}"
    rows = (tmp_path / "metrics.csv").read_text().splitlines()
    assert len(rows) == 1 + len(paper.RUNS)


def test_a_missing_scenario_folder_is_a_named_error(tmp_path):
    with pytest.raises(quadsim.ScenarioError, match="fig08_step_1m.toml is not there"):
        paper.regenerate(tmp_path, scenarios=tmp_path / "nowhere")
