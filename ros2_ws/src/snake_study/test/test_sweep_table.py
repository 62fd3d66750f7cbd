"""The sweep table on its own: the header, growth, torn rows, corrupt files and the lock."""

import csv
import os

import pytest
from snake_study.sweep_table import (
    INPUT_COLUMNS,
    LINE_BREAK,
    OUTPUT_COLUMNS,
    CsvTable,
    TableError,
    TableLockedError,
    read_table,
    table_lock,
)


def _rows(path):
    with open(path, newline="", encoding="utf-8") as f:
        return list(csv.reader(f))


def test_first_row_writes_the_fixed_columns_then_its_extra_keys_sorted(tmp_path):
    t = CsvTable(tmp_path / "t.csv")
    t.append({"case_id": "a", "speed": "0.1", "zeta": "z", "beta": "b"})
    t.close()
    header, row = _rows(tmp_path / "t.csv")
    assert header == [*INPUT_COLUMNS, *OUTPUT_COLUMNS, "beta", "zeta"]
    assert row[header.index("case_id")] == "a" and row[header.index("zeta")] == "z"
    assert row[header.index("gait")] == ""  # a key the row lacks is empty


def test_a_new_key_grows_the_header_and_pads_the_old_rows(tmp_path):
    path = tmp_path / "t.csv"
    t = CsvTable(path)
    t.append({"case_id": "a", "speed": "1"})
    t.append({"case_id": "b", "speed": "2", "new": "x"})
    t.close()
    rows = read_table(path)
    assert [r["case_id"] for r in rows] == ["a", "b"]
    assert rows[0]["new"] == "" and rows[1]["new"] == "x"
    assert not path.with_name("t.csv.tmp").exists()
    assert CsvTable(path).done == {"a", "b"}


def test_values_with_commas_and_quotes_round_trip_and_line_breaks_fold(tmp_path):
    path = tmp_path / "t.csv"
    t = CsvTable(path)
    t.append({"case_id": "a", "error": 'ValueError: a, "quoted"\nsecond\r\nthird'})
    t.append({"case_id": "b", "error": ""})
    t.close()
    assert len(path.read_bytes().splitlines()) == 3  # one row per line
    assert read_table(path)[0]["error"] == f'ValueError: a, "quoted"{LINE_BREAK}second' \
        f"{LINE_BREAK}third"
    assert CsvTable(path).done == {"a", "b"}  # and the table reopens


def test_reopening_cuts_a_torn_last_row_and_forgets_its_case(tmp_path):
    path = tmp_path / "t.csv"
    t = CsvTable(path)
    for c in "abc":
        t.append({"case_id": c, "speed": "1"})
    t.close()
    whole = path.read_bytes()
    path.write_bytes(whole + b"d,lateral_undulation,f")  # a writer killed mid-row
    assert read_table(path)[-1]["case_id"] == "c"  # the loader leaves the torn row out
    t = CsvTable(path)
    assert t.done == {"a", "b", "c"}
    assert path.read_bytes() == whole  # and the writer cuts it
    t.append({"case_id": "d", "speed": "1"})
    t.close()
    assert [r["case_id"] for r in read_table(path)] == ["a", "b", "c", "d"]


def test_a_malformed_row_before_the_last_is_an_error_naming_its_line(tmp_path):
    path = tmp_path / "t.csv"
    path.write_text("case_id,speed\na,1\nb\nc,3\n", encoding="utf-8")
    with pytest.raises(TableError, match=r"t\.csv: malformed row at line 3 \(1 fields"):
        CsvTable(path)
    with pytest.raises(TableError, match=r"t\.csv: malformed row at line 3"):
        read_table(path)


@pytest.mark.parametrize("content, message", [
    (b"\xff\xfe binary", "not UTF-8 text at byte 0"),
    (b"\xff\xfe\nbinary\n", "not UTF-8 text at byte 0"),
    (b"x,y\n1,2\n", "no case_id column"),
    (b"notes without a newline", "no header line"),
])
def test_foreign_files_are_refused(tmp_path, content, message):
    path = tmp_path / "t.csv"
    path.write_bytes(content)
    with pytest.raises(TableError, match=message):
        CsvTable(path)
    with pytest.raises(TableError, match=r"t\.csv: (not a sweep table|empty)"):
        read_table(path)
    assert path.read_bytes() == content  # nothing was cut or rewritten


def test_a_folder_or_an_empty_table_is_refused(tmp_path):
    with pytest.raises(TableError, match="is a folder"):
        CsvTable(tmp_path)
    with pytest.raises(TableError, match="is a folder"):
        read_table(tmp_path)
    (tmp_path / "e.csv").write_text("case_id,speed\n", encoding="utf-8")
    with pytest.raises(TableError, match="no rows"):
        read_table(tmp_path / "e.csv")
    (tmp_path / "r.csv").write_text("case_id,other\na,1\n", encoding="utf-8")
    with pytest.raises(TableError, match="no speed column"):
        read_table(tmp_path / "r.csv", required=("case_id", "speed"))


def test_the_lock_admits_one_writer_and_names_the_holder(tmp_path):
    path = tmp_path / "t.csv"
    with table_lock(path) as lock:
        assert lock.read_text().strip() == str(os.getpid())
        with pytest.raises(TableLockedError, match=rf"another sweep \(pid {os.getpid()}\)"):
            with table_lock(path):
                pass
    with table_lock(path):  # released on exit
        pass


def test_a_forked_child_does_not_hold_the_lock(tmp_path):
    path = tmp_path / "t.csv"
    with table_lock(path):
        pid = os.fork()
        if pid == 0:  # the child's copy of the lock fd is closed at fork
            os._exit(0)
        os.waitpid(pid, 0)
    r, w = os.pipe()
    pid = os.fork()
    if pid == 0:  # a fresh process can take it once the parent let go
        try:
            with table_lock(path):
                os.write(w, b"ok")
        finally:
            os._exit(0)
    os.waitpid(pid, 0)
    assert os.read(r, 2) == b"ok"
