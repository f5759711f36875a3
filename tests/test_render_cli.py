"""The command line around the pictures: `fsi study` writes a report, and the log of the
libraries (FFCx's compiler lines, logged to the root logger by distutils) shows only at -v."""

from __future__ import annotations

import subprocess
import sys

from fsi import cli

LOG = """
import logging, sys
from fsi.cli import _logging
_logging(int(sys.argv[1]), False)
logging.getLogger().setLevel(logging.INFO)  # as distutils.log.set_verbosity does
logging.getLogger().info("x86_64-linux-gnu-gcc -shared")
logging.getLogger("fsi.run").info("fsi says")
logging.getLogger("ffcx").warning("ffcx warns")
"""


def _log(verbose: int) -> str:
    done = subprocess.run(
        [sys.executable, "-c", LOG, str(verbose)], capture_output=True, text=True, check=True
    )
    return done.stderr


def test_compiler_lines_only_at_verbose():
    quiet = _log(0)
    assert "fsi says" in quiet and "ffcx warns" in quiet
    assert "x86_64-linux-gnu-gcc" not in quiet
    assert "x86_64-linux-gnu-gcc" in _log(1)


def test_study_with_out_writes_its_report(tmp_path, monkeypatch):
    def fake_study(name, argv):
        from fsi.io.atomic import write_json

        write_json(tmp_path / f"{name}.json", {"error": 0.01})
        return 0

    monkeypatch.setattr(cli, "_module_main", fake_study)
    assert cli.main(["study", "plate", "--quick", "--out", str(tmp_path)]) == 0
    page = (tmp_path / "report.html").read_text()
    assert "fsi study: plate" in page and "plate.json" in page
    (tmp_path / "report.html").unlink()
    assert cli.main(["study", "plate", f"--out={tmp_path}"]) == 0
    assert (tmp_path / "report.html").is_file()


def test_view_and_render_refuse_a_folder_that_is_not_a_run(tmp_path, capsys):
    assert cli.main(["view", str(tmp_path)]) == 2
    assert cli.main(["render", str(tmp_path), "--size", "64x48"]) == 2
    assert "not a run's output directory" in capsys.readouterr().err
