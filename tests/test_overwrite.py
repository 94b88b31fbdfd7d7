"""``--overwrite`` removes every file a run writes, of any kind of run, and nothing else."""

from annulus import io

#: Files of a static, a dynamic and a Lamé run (each kind writes some of them).
PROJECT = ["result.json", "state.npz", "final.vtu", "final.npz", "shape.png", "top.png",
           "energy.png", "slopes.png", "extent.png", "wavenumber.png", "energies_time.png",
           "series.pvd", "frames/frame_00000.vtu", "frames/frame_00010.vtu",
           ".result.json.k2j3h4.tmp", ".final.vtu.tmp.vtu"]
#: Files a user may keep beside a run.
USER = ["notes.txt", "my_plot.png", "frames/README.md", "frame_00000.vtu", "old/result.json"]


def test_overwrite_clears_every_kind_of_run_and_keeps_the_users_files(tmp_path):
    """After a dynamic or Lamé run, an overwriting run finds none of its files left."""
    for name in PROJECT + USER:
        (tmp_path / name).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / name).write_text("x")
    io.prepare_folder(tmp_path, overwrite=True)
    left = sorted(str(p.relative_to(tmp_path)) for p in tmp_path.rglob("*") if p.is_file())
    assert left == sorted(USER)


def test_an_emptied_frames_folder_is_removed(tmp_path):
    """The frames folder goes with its frames unless the user keeps something in it."""
    (tmp_path / "frames").mkdir()
    (tmp_path / "frames" / "frame_00005.vtu").write_text("x")
    (tmp_path / "result.json").write_text("{}")
    io.prepare_folder(tmp_path, overwrite=True)
    assert sorted(p.name for p in tmp_path.iterdir()) == []
