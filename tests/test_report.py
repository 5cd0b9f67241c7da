"""``waiter report DIR``: one self-contained HTML page, rendered in headless Chromium and read back."""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
CHROMIUM = next((p for p in (shutil.which("chromium"), shutil.which("chromium-browser"), shutil.which("google-chrome")) if p), None)


@pytest.fixture(scope="module")
def report(tmp_path_factory) -> Path:
    d = tmp_path_factory.mktemp("report") / "cones"
    shutil.copytree(ROOT / "results" / "cones", d)
    shutil.rmtree(d / "plots", ignore_errors=True)
    res = subprocess.run([sys.executable, "-m", "benchmarks", "report", str(d)], capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr
    assert res.stdout.strip() == str(d / "report.html")
    return d / "report.html"


def test_the_report_is_one_file_that_refers_to_nothing_outside_it(report):
    page = report.read_text()
    assert page.startswith("<!DOCTYPE html>")
    assert not re.search(r"""(src|href)=["'](?!data:)""", page), "a reference outside the page"
    assert "<script" not in page
    figures = re.findall(r'src="data:image/png;base64,', page)
    assert len(figures) == len(list((report.parent / "plots").glob("*.png"))) >= 2
    for section in ("Figures", "Statistics", "Runs", "Campaign definition", "Versions and machine"):
        assert f"<h2>{section}</h2>" in page


@pytest.mark.skipif(CHROMIUM is None, reason="needs Chromium (Debian: apt-get install chromium)")
def test_the_report_renders_in_a_browser_with_its_tables_and_figures(report, tmp_path):
    base = [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars", f"--user-data-dir={tmp_path / 'profile'}"]
    dom = subprocess.run([*base, "--dump-dom", report.as_uri()], capture_output=True, text=True, timeout=120).stdout
    assert "Campaign cones" in dom and "<table" in dom
    assert dom.count("<tr>") > 14  # the run table alone has 14 rows
    shot = tmp_path / "report.png"
    subprocess.run([*base, f"--screenshot={shot}", "--window-size=1200,1600", report.as_uri()], capture_output=True, timeout=120)
    assert shot.is_file() and shot.stat().st_size > 10_000
    import matplotlib.image as mpimg

    pixels = mpimg.imread(shot)
    assert pixels.shape[0] >= 1000 and np.std(pixels[..., :3]) > 0.05  # something drawn, not a blank page
