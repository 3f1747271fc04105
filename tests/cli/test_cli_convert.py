"""`atepomdp convert`: .POMDP <-> .pomdpx by suffix, arrays kept, bad targets refused."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from helpers import run_cli

from atepomdp.formats.pomdp_read import read_pomdp
from atepomdp.formats.pomdp_write import write_pomdp
from atepomdp.pomdp.examples import corridor


def test_convert_there_and_back(tmp_path: Path):
    source = tmp_path / "corridor.POMDP"
    write_pomdp(corridor(), source)
    xml = tmp_path / "corridor.pomdpx"
    code, out, _ = run_cli(["convert", str(source), str(xml)])
    assert code == 0
    assert out.strip() == f"wrote {xml}: 5 states, 2 actions, 2 observations"
    assert xml.read_text().startswith('<?xml version="1.0"')
    back = tmp_path / "back.POMDP"
    code, _, _ = run_cli(["convert", str(xml), str(back)])
    assert code == 0
    a, b = read_pomdp(source), read_pomdp(back)
    for field in ("T", "O", "R", "start"):
        assert np.array_equal(getattr(a, field), getattr(b, field))


def test_convert_refuses_unknown_formats_and_bad_input(tmp_path: Path):
    source = tmp_path / "corridor.POMDP"
    write_pomdp(corridor(), source)
    code, _, err = run_cli(["convert", str(source), str(tmp_path / "c.json")])
    assert code == 2 and "unknown model format '.json'" in err
    bad = tmp_path / "bad.pomdpx"
    bad.write_text("<pomdpx><Discount>0.9</Discount>\n</pomdpx>\n")
    code, _, err = run_cli(["convert", str(bad), str(tmp_path / "out.POMDP")])
    assert code == 1
    assert err.startswith(f"Error: {bad}:1:1: <pomdpx> needs a <Variable>")
    assert not (tmp_path / "out.POMDP").exists()
