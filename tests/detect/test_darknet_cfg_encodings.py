"""A Darknet cfg is decoded as every text file is (:func:`camrange.textfiles.decode_text`).

Before: the cfg reader decoded UTF-8 on its own, so a cfg saved by Windows
PowerShell 5's ``>`` or ``Out-File`` (UTF-16 after its byte-order mark) was
refused as "binary data, not a Darknet cfg (text); are the cfg and the
weights swapped?". The ``.weights`` file given as the cfg keeps that message.
"""

from __future__ import annotations

import codecs

import pytest

from camrange.detect.darknet_cfg import parse_cfg
from camrange.errors import CamrangeError
from tests.detect._darknet_cases import TINY_CFG


@pytest.mark.parametrize(
    "data",
    [
        TINY_CFG.encode("utf-16"),  # PowerShell 5's '>': UTF-16 LE after its mark
        codecs.BOM_UTF16_BE + TINY_CFG.encode("utf-16-be"),
        TINY_CFG.encode("utf-32"),
        codecs.BOM_UTF8 + TINY_CFG.encode(),  # a Windows editor's UTF-8 mark: dropped, as before
    ],
)
def test_a_cfg_with_a_byte_order_mark_reads_as_the_utf8_one(tmp_path, data):
    plain = tmp_path / "plain.cfg"
    plain.write_text(TINY_CFG, encoding="utf-8")
    marked = tmp_path / "marked.cfg"
    marked.write_bytes(data)
    assert parse_cfg(marked) == parse_cfg(plain)


def test_binary_data_still_says_the_files_may_be_swapped(tmp_path):
    weights = tmp_path / "tiny.weights"
    weights.write_bytes(b"\x00\x00\x00\x00\x02\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x9a\x99\x19\xbf")
    with pytest.raises(CamrangeError) as info:
        parse_cfg(weights)
    assert str(info.value) == (
        f"{weights}: binary data, not a Darknet cfg (text); are the cfg and the weights swapped?"
    )


def test_a_cfg_not_in_utf8_names_the_byte_after_a_utf8_mark(tmp_path):
    """The offset was counted from after the mark: 'byte 0x..' named the wrong byte."""
    latin1 = tmp_path / "latin1.cfg"
    data = codecs.BOM_UTF8 + TINY_CFG.replace("# comments", "# caf\xe9").encode("latin-1")
    latin1.write_bytes(data)
    at = data.index(b"\xe9")
    with pytest.raises(CamrangeError) as info:
        parse_cfg(latin1)
    assert str(info.value) == (
        f"{latin1}: not UTF-8 text (byte 0xe9 at offset {at}), not a Darknet cfg (save it as UTF-8)"
    )


def test_a_cfg_in_utf16_without_its_mark_is_said_as_other_text_files(tmp_path):
    """Not "binary data ... swapped?": the NULs are UTF-16's, as camera files and tables say."""
    path = tmp_path / "tiny.cfg"
    path.write_bytes("[net]\nwidth=416\n".encode("utf-16-le"))  # PowerShell's encoding, no mark
    with pytest.raises(CamrangeError) as refused:
        parse_cfg(path)
    said = "UTF-16 without a byte-order mark? save it as UTF-8"
    assert str(refused.value) == f"{path}: not a Darknet cfg ({said})"


@pytest.mark.parametrize("kind", ["cfg", "weights"])
@pytest.mark.parametrize(("make", "reason"), [(None, "no such file"), ("folder", "a folder, not a file")])
def test_a_missing_or_folder_input_is_said_as_every_unreadable_input(tmp_path, kind, make, reason):
    from camrange.detect.darknet_cfg import read_weights

    path = tmp_path / f"tiny.{kind}"
    if make == "folder":
        path.mkdir()
    read = parse_cfg if kind == "cfg" else read_weights
    with pytest.raises(CamrangeError) as refused:
        read(path)
    # was "F: cannot read Darknet cfg (No such file or directory)", "(Is a directory)"
    assert str(refused.value) == f"cannot read Darknet {kind} {path}: {reason}"
