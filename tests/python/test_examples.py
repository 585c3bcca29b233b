"""`dgpsolver examples`: the bundled examples are the repository's examples/ folder, each
listed with a line about it; copied by name, by name without suffix or all at once, never
over an existing file."""

from __future__ import annotations

import pytest
from conftest import EXAMPLES, run_cli
from dgpsolver.examples import DESCRIPTIONS, FOLDER, copy_examples, examples, find


def repository_examples() -> list[str]:
    return sorted(p.relative_to(EXAMPLES).as_posix() for p in EXAMPLES.rglob("*") if p.is_file())


def test_the_bundled_examples_are_the_repositorys():
    assert FOLDER.resolve() == EXAMPLES.resolve()
    assert [e.name for e in examples()] == repository_examples()


def test_every_example_has_its_line():
    assert sorted(DESCRIPTIONS) == repository_examples()
    assert all(e.description == DESCRIPTIONS[e.name] and "\n" not in e.description for e in examples())


def test_the_listing_names_each_example_with_its_line():
    code, out, err = run_cli("examples")
    assert (code, err) == (0, "")
    lines = out.splitlines()
    for example in examples():
        assert any(line.split(None, 1) == [example.name, example.description] for line in lines), example.name
    assert lines[-1].startswith("copy one with `dgpsolver examples NAME [-o DIR]`")


def test_copied_by_name_or_stem_as_the_same_bytes(tmp_path):
    code, out, err = run_cli("examples", "table_5_3", "special/square_frame.txt", "-o", str(tmp_path / "mine"))
    assert (code, err) == (0, "")
    names = ["table_5_3.json", "table_5_3.txt", "special/square_frame.txt"]
    assert out.splitlines() == [str(tmp_path / "mine" / n) for n in names]
    for name in names:
        assert (tmp_path / "mine" / name).read_bytes() == (EXAMPLES / name).read_bytes()


def test_all_of_them_into_the_current_folder(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, out, _ = run_cli("examples", "--all")
    assert code == 0 and out.splitlines() == repository_examples()
    assert sorted(p.relative_to(tmp_path).as_posix() for p in tmp_path.rglob("*") if p.is_file()) == out.split()


def test_nothing_is_overwritten(tmp_path, capsys):
    (tmp_path / "table_5_3.txt").write_text("mine")
    with pytest.raises(ValueError, match=r"table_5_3.txt exists: nothing copied"):
        copy_examples(["table_5_2.txt", "table_5_3.txt"], tmp_path)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["table_5_3.txt"]
    assert (tmp_path / "table_5_3.txt").read_text() == "mine"


@pytest.mark.parametrize(
    "args, message",
    [
        (["nope"], "no example is named 'nope' (`dgpsolver examples` lists them)"),
        (["../pyproject.toml"], "no example is named '../pyproject.toml'"),
        (["table_5_2.txt", "--all"], "give NAME or --all, not both"),
        (["-o", "somewhere"], "-o: give the examples to copy (NAME or --all)"),
    ],
)
def test_bad_requests_are_one_line_errors(tmp_path, monkeypatch, args, message):
    monkeypatch.chdir(tmp_path)
    code, out, err = run_cli("examples", *args)
    assert (code, out) == (2, "") and err.startswith("dgpsolver: error: ") and message in err and err.count("\n") == 1
    assert list(tmp_path.iterdir()) == []


def test_find_keeps_the_order_asked_and_each_once():
    assert [e.name for e in find(["table_5_2.txt", "table_5_2", "best_2_cables.txt"])] == [
        "table_5_2.txt",
        "table_5_2.json",
        "best_2_cables.txt",
    ]
