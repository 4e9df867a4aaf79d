"""``python -m optim.paper``: runs a folder of studies and writes the findings table from their results."""
import yaml

from optim.paper import main
from optim.reporting._anchor import anchor


def test_paper_runner_writes_summary(tmp_path, monkeypatch):
    import optim.paper
    from optim.pipeline import run

    # the summary is built from each study's results.json and report.md's headings, not from its figures: the
    # studies run without drawing them (the figure process costs more CPU than the two-speed study itself)
    monkeypatch.setattr(optim.paper, "run_study", lambda study, out, caches: run(study, out, caches=caches, figures=False))
    studies = tmp_path / "studies"
    studies.mkdir()
    (studies / "fig4.yaml").write_text(yaml.safe_dump({
        "study": "fig4", "vehicle": {"preset": "light_commercial_vehicle"},
        "maneuver": {"kind": "step_steer", "steer_deg": 1.0, "speeds_kmh": [40, 80]},
        "variants": {"finding": "Fig. 4", "claim": "Longer wears less.", "items": [
            {"name": "long", "modify": [{"name": "wheelbase_scale", "value": 1.1}], "expect": {"change": "lower"}}]}}))
    out = tmp_path / "out"
    assert main(["--studies", str(studies), "--out", str(out)]) == 0
    text = (out / "README.md").read_text()
    row = next(line for line in text.splitlines() if line.startswith("| [Fig. 4]"))
    assert "(fig4/report.md#fig-4-the-papers-claim-and-the-verdict)" in row
    assert "Longer wears less." in row
    assert "**holds only under the fixed-input comparison**" in row
    assert (out / "fig4" / "report.md").is_file()


def test_anchor_like_github():
    assert anchor("Fig. 8 / Table 1: the paper's claim and the verdict") == "fig-8--table-1-the-papers-claim-and-the-verdict"


def test_empty_folder_is_an_error(tmp_path, capsys):
    assert main(["--studies", str(tmp_path), "--out", str(tmp_path / "o")]) == 2
    assert "no study files" in capsys.readouterr().err
