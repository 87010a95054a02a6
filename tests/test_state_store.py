"""The state folder's file format and keys (no GL): snapshots read back exactly, a damaged
file is refused, and the key follows what simulations see (not the camera or output keys,
but the seed, fps, any pass key, an asset's bytes, the renderer)."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from noisefx.scene.loader import load_scene
from noisefx.scene.overrides import apply_sets, with_overrides
from noisefx.scene.state_store import StateError, decode, encode, open_store, scene_key
from tests.scenes import write_scene


def test_encode_decode_round_trip() -> None:
    snap = [(b"\x00\x01" * 5, None), b"", (1, 2.5, "x", True, [b"abc"])]
    assert decode(encode(snap, 3, "k"), step=3, key="k") == snap


@pytest.mark.parametrize("cut", [1, 10, 30])
def test_a_truncated_or_foreign_file_is_refused(cut: int) -> None:
    data = encode([(b"x" * 100, b"y" * 7)], 0, "k")
    with pytest.raises(ValueError):
        decode(data[:-cut])
    with pytest.raises(ValueError):
        decode(b"PK\x03\x04" + data)
    with pytest.raises(TypeError, match="cannot be saved"):
        encode([object()], 0, "k")


def test_the_key_ignores_camera_and_output_keys_but_not_what_a_simulation_sees() -> None:
    base = load_scene("particles")
    key = scene_key(base, "llvmpipe")
    same = [with_overrides(base, size=(64, 36)),
            apply_sets(base, ["render.exposure=2", "camera.fov=30", "render.snapshot_every=5"])]
    for config in same:
        assert scene_key(config, "llvmpipe") == key
    other = [with_overrides(base, seed=3), with_overrides(base, fps=24.0),
             apply_sets(base, ["particles.count=1000"])]
    keys = {scene_key(c, "llvmpipe") for c in other}
    assert key not in keys and len(keys) == 3
    assert scene_key(base, "another GPU") != key


def test_an_asset_counts_by_its_bytes(tmp_path: Path) -> None:
    profile = Path(load_scene("fire_campfire").fire.units[0].profile)
    shutil.copy(profile, tmp_path / "p.png")
    scene = write_scene(tmp_path, '[fire]\n[[fire.units]]\nprofile = "p.png"\n')
    key = scene_key(load_scene(str(scene)), "r")
    data = (tmp_path / "p.png").read_bytes()
    (tmp_path / "p.png").write_bytes(data + b"\x00")       # same path, other bytes
    assert scene_key(load_scene(str(scene)), "r") != key


def test_open_store_refuses_a_file(tmp_path: Path) -> None:
    (tmp_path / "f").write_text("")
    with pytest.raises(StateError, match="not a folder"):
        open_store(tmp_path / "f", load_scene("sky"), "r")
