"""`sweep --engine mujoco` writes the planar sweep's table with an engine column; planar and
3D rows can share one table, and fronts read either engine's rows."""

import pytest
from snake_study.cli import sweep
from snake_study.fronts import analyse, load_table
from snake_study.sweep_table import INPUT_COLUMNS, OUTPUT_COLUMNS, TableError, read_table

ARGS = ["--samples", "2", "--gaits", "lateral_undulation", "sinus_lifting", "--envs", "f",
        "--omega-range", "4", "8", "--alpha-range", "0.8", "1.0", "--periods", "0.2",
        "--workers", "1", "--no-progress"]


def test_one_table_both_engines(tmp_path) -> None:
    table = tmp_path / "t.csv"
    assert sweep.main(["--out", str(table), *ARGS]) == 0
    assert sweep.main(["--out", str(table), *ARGS, "--engine", "mujoco"]) == 0
    rows = read_table(table)
    header = list(rows[0])
    assert header[:len(INPUT_COLUMNS) + len(OUTPUT_COLUMNS)] == [*INPUT_COLUMNS,
                                                                 *OUTPUT_COLUMNS]
    engines = [r["engine"] for r in rows]
    assert engines.count("planar") == 4 and engines.count("mujoco") == 4
    assert all(r["status"] == "ok" for r in rows)
    assert {r["friction"] for r in rows if r["engine"] == "mujoco"} == {"viscous"}
    # resumed: nothing is run twice
    assert sweep.main(["--out", str(table), *ARGS, "--engine", "mujoco"]) == 0
    assert len(read_table(table)) == 8
    with pytest.raises(TableError, match="choose one"):
        load_table(table)
    for engine in ("planar", "mujoco"):
        got = load_table(table, engine)
        assert len(got) == 4 and {r["engine"] for r in got} == {engine}
        assert analyse(got)  # the fronts of one engine
