import runpy
from pathlib import Path


def test_the_monitor_your_own_model_example_detects_its_change(capsys):
    runpy.run_path(str(Path(__file__).parents[1] / "examples" / "monitor_your_model.py"))
    out = capsys.readouterr().out
    first = int(out.split("first alarm at sample ")[1].split()[0])
    assert 3000 <= first < 3100, out
