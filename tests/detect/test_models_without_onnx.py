"""Without the ``convert`` extra (the ``onnx`` package), ``models install`` says so before its 66 MB
download, and the "not installed" message names the extra too (a core install, the README's first
command, used to download, verify and extract, then stop at the conversion)."""

from __future__ import annotations

import sys

import pytest

from camrange.detect import models as models_mod
from camrange.detect.models import default_model_path, install_default_model
from camrange.errors import CamrangeError


@pytest.fixture
def no_onnx(tmp_path, monkeypatch):
    """An empty cache, and onnx not importable (None in sys.modules: Python's import raises ImportError)."""
    monkeypatch.setenv("CAMRANGE_CACHE", str(tmp_path / "cache"))
    monkeypatch.setitem(sys.modules, "onnx", None)
    monkeypatch.setattr(models_mod.subprocess, "run", lambda *a, **k: pytest.fail("pip was run"))


def test_install_says_the_extra_before_any_download(no_onnx, cli):
    code, out, err = cli("models", "install", "--quiet")
    assert code == 2 and out == ""
    assert err.splitlines() == [
        "camrange: error: camrange models install (its Darknet to ONNX conversion) needs the 'onnx' "
        "package: pip install 'camrange[convert]'"
    ]


def test_install_from_a_local_archive_says_it_before_reading_it(no_onnx, tmp_path):
    with pytest.raises(ImportError, match=r"pip install 'camrange\[convert\]'"):  # not "file not found"
        install_default_model(source=tmp_path / "missing.tar.gz", progress=False)


def test_not_installed_names_the_extra_too(no_onnx, cli):
    with pytest.raises(CamrangeError) as info:
        default_model_path()
    assert str(info.value) == (
        "default detector not installed: run 'camrange models install' "
        "(after pip install 'camrange[convert]')"
    )
