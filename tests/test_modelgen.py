from pipeline import modelgen


def test_committed_sdf_files_match_their_parameters():
    """Regenerates every SDF from its parameter file and compares with the committed file."""
    files = modelgen.generated_files()
    assert {p.name for p in files} >= {"dlr_hit_2.sdf", "kuka_lwr4.sdf", "table.sdf"}
    for path, text in files.items():
        assert path.read_text() == text, f"{path} is stale: run python -m pipeline.modelgen"


def test_check_mode_reports_fresh_files():
    assert modelgen.main(["--check"]) == 0
