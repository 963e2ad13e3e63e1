"""Learned maps are saved atomically with metadata; bad files are rejected with a clear error."""

import numpy as np
import pytest

from brain.maps import MapsError, load_maps, save_maps


def test_round_trip_keeps_maps_and_metadata(tmp_path):
    W = np.random.default_rng(0).random((2, 2, 3, 4))
    path = save_maps(tmp_path / "m.npz", {"gain_map": W}, {"note": "x"})
    maps, meta = load_maps(path, expect={"gain_map": W.shape})
    assert np.array_equal(maps["gain_map"], W)
    assert meta["note"] == "x" and meta["format"] == "lookreach-maps"
    assert [p.name for p in tmp_path.iterdir()] == ["m.npz"]  # no temporary file left behind


def test_truncated_file_is_rejected(tmp_path):
    path = save_maps(tmp_path / "m.npz", {"gain_map": np.ones((2, 3))}, {})
    path.write_bytes(path.read_bytes()[:100])
    with pytest.raises(MapsError, match="not a readable lookreach maps file"):
        load_maps(path)


def test_shape_mismatch_and_missing_map_are_rejected(tmp_path):
    path = save_maps(tmp_path / "m.npz", {"gain_map": np.ones((2, 3))}, {})
    with pytest.raises(MapsError, match=r"'gain_map' has shape \(2, 3\).*needs \(4, 4\)"):
        load_maps(path, expect={"gain_map": (4, 4)})
    with pytest.raises(MapsError, match="'hebbian' is missing"):
        load_maps(path, expect={"hebbian": (1,)})


def test_nan_maps_are_neither_saved_nor_loaded_and_the_old_file_survives(tmp_path):
    path = save_maps(tmp_path / "m.npz", {"gain_map": np.ones(3)}, {})
    with pytest.raises(MapsError, match="NaN"):
        save_maps(path, {"gain_map": np.array([1.0, np.nan, 2.0])}, {})
    maps, _ = load_maps(path)
    assert np.array_equal(maps["gain_map"], np.ones(3))


def test_missing_file_and_foreign_npz(tmp_path):
    with pytest.raises(MapsError, match="no such maps file"):
        load_maps(tmp_path / "nope.npz")
    foreign = tmp_path / "f.npz"
    np.savez(foreign, meta=np.array('{"format": "other"}'), a=np.ones(2))
    with pytest.raises(MapsError, match="not a lookreach maps file"):
        load_maps(foreign)


def _npz(path, meta: str, **arrays):
    np.savez(path, meta=np.array(meta), **arrays)
    return path


@pytest.mark.parametrize(
    ("make", "expected"),
    [
        (lambda p: p.write_bytes(b"") or p, "not a readable lookreach maps file"),  # was numpy's EOFError
        (lambda p: _npz(p, "[1, 2]", gain_map=np.ones(2)), "its meta is not a JSON object"),
        (lambda p: _npz(p, "[" * 100_000 + "]" * 100_000, gain_map=np.ones(2)), "nested too deeply"),
        (
            lambda p: _npz(p, '{"format": "lookreach-maps", "format_version": 1}', gain_map=np.array(["a", "b"])),
            "holds <U1 values, not real numbers",
        ),
        (
            lambda p: _npz(p, '{"format": "lookreach-maps", "format_version": 1}', gain_map=np.ones(2) * 1j),
            "holds complex128 values",
        ),
    ],
)
def test_files_that_numpy_or_json_read_but_are_no_maps_are_rejected(tmp_path, make, expected):
    path = make(tmp_path / "m.npz")
    with pytest.raises(MapsError, match=expected):
        load_maps(path)


def _looking(brain) -> dict:
    return {"looking": {"retina": list(brain.config.looking.retina.shape), "naive_gains": [1.0, 1.0]}}


def test_reach_metadata_that_is_not_an_object_is_rejected(tmp_path):
    from brain.controller import Brain, BrainConfig

    brain = Brain(BrainConfig())
    gain = brain.looking.gain.W
    reach = brain.sim.weights("reach.map")
    path = save_maps(
        tmp_path / "m.npz", {"gain_map": gain, "reach_map": reach}, {**_looking(brain), "reaching": ["pan", "tilt"]}
    )
    with pytest.raises(MapsError, match="'reaching' is not a JSON object"):
        brain.load_maps(path)


def test_a_folder_a_text_file_and_an_unwritable_place_are_named_as_such(tmp_path):
    with pytest.raises(MapsError, match="not a file"):
        load_maps(tmp_path)  # it exists: "no such maps file" was wrong
    text = tmp_path / "notes.py"
    text.write_text("print('hello')\n")
    with pytest.raises(MapsError, match=r"not a readable lookreach maps file \(not an .npz archive\)"):
        load_maps(text)  # numpy's own message spoke of pickles and allow_pickle
    with pytest.raises(MapsError, match=r"^/proc/x.npz: cannot write there"):
        save_maps("/proc/x.npz", {"gain_map": np.ones(2)}, {})  # not the temporary file's name


def _header(version, shapes=None) -> str:
    import json

    doc = {"format": "lookreach-maps", "format_version": version}
    if shapes is not None:
        doc["shapes"] = shapes
    return json.dumps(doc)


@pytest.mark.parametrize(
    ("make", "expected"),
    [
        (lambda p: _npz(p, _header(True, {"gain_map": [2]}), gain_map=np.ones(2)), "maps format version True"),
        (lambda p: _npz(p, _header(1.0, {"gain_map": [2]}), gain_map=np.ones(2)), "maps format version 1.0"),
        (lambda p: _npz(p, _header("1", {"gain_map": [2]}), gain_map=np.ones(2)), "maps format version '1'"),
        (lambda p: _npz(p, _header(1), gain_map=np.ones(2)), "'shapes' does not list the maps it holds"),
        (lambda p: _npz(p, _header(1, {"gain_map": [3]}), gain_map=np.ones(2)), r"has shape \(2,\), its meta says"),
        (lambda p: np.savez(p, meta=np.ones(3), gain_map=np.ones(2)) or p, "its meta is not text"),
        (lambda p: _npz(p, "not json at all", gain_map=np.ones(2)), "its meta is not JSON"),
    ],
)
def test_metadata_that_does_not_describe_the_file_is_rejected(tmp_path, make, expected):
    with pytest.raises(MapsError, match=expected):
        load_maps(make(tmp_path / "m.npz"))


def test_an_array_header_that_claims_more_than_its_entry_holds_is_refused_before_allocating(tmp_path):
    """A crafted header claiming 8 TB gave numpy's MemoryError traceback; it is refused from the header alone."""
    import io
    import zipfile

    small = io.BytesIO()
    np.lib.format.write_array(small, np.zeros(8))
    raw = small.getvalue().replace(b"(8,)", b"(1000000000000,)")
    path = tmp_path / "bomb.npz"
    with zipfile.ZipFile(path, "w") as z:
        z.writestr("meta.npy", _npy(np.array(_header(1, {"gain_map": [10**12]}))))
        z.writestr("gain_map.npy", raw)
    with pytest.raises(MapsError, match=r"map 'gain_map' claims shape \(1000000000000,\) \(8000000000000 bytes\)"):
        load_maps(path)


def _npy(arr) -> bytes:
    import io

    buf = io.BytesIO()
    np.lib.format.write_array(buf, arr)
    return buf.getvalue()


def test_a_brain_refuses_maps_whose_architecture_it_cannot_check(tmp_path):
    from brain.controller import Brain, BrainConfig

    brain = Brain(BrainConfig())
    maps = {"gain_map": brain.looking.gain.W, "reach_map": brain.sim.weights("reach.map")}
    meta = brain.maps_meta()
    del meta["reaching"]["gaze_axes"]
    with pytest.raises(MapsError, match="the reach map's metadata lacks 'gaze_axes'"):
        brain.load_maps(save_maps(tmp_path / "a.npz", maps, meta))
    meta = brain.maps_meta()
    meta["looking"]["retina"] = [32, 24, 16]
    with pytest.raises(MapsError, match=r"gain map learned on retina \[32, 24, 16\], this brain's: \[64, 48, 16\]"):
        brain.load_maps(save_maps(tmp_path / "b.npz", {"gain_map": maps["gain_map"]}, meta))
    brain.load_maps(save_maps(tmp_path / "c.npz", maps, brain.maps_meta()))  # the same, complete: taken


def test_saving_over_a_folder_names_the_file_asked_for_and_leaves_no_temporary_file(tmp_path):
    (tmp_path / "m.npz").mkdir()
    with pytest.raises(MapsError, match=r"m.npz: cannot write there \(Is a directory\)"):
        save_maps(tmp_path / "m.npz", {"gain_map": np.ones(2)}, {})
    assert [p.name for p in tmp_path.iterdir()] == ["m.npz"]


def test_a_symlink_loop_is_named_as_such(tmp_path):
    loop = tmp_path / "loop.npz"
    loop.symlink_to(loop)
    with pytest.raises(MapsError, match="a symbolic link to nothing readable"):
        load_maps(loop)
