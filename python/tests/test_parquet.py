"""`mavguide batch --out runs.parquet`: pandas and polars read the Parquet file as the runs CSV
(`--out runs.csv`), with the same columns in the same order, the same rows and every value the
same, each column typed (docs/contract.md)."""

import csv
import math

import pandas as pd
import polars as pl
import polars.testing
import pytest

TEXT = {"outcome", "class", "infeasible_reason", "scenario", "sweep_param", "sweep_value"}
INTEGER = {"index", "transitions", "missed_corners", "collision_obstacle"}


@pytest.fixture(scope="module")
def runs(cli, tmp_path_factory):
    """One sweep flown twice, into runs.csv and runs.parquet: 2 x 32 runs with collisions."""
    d = tmp_path_factory.mktemp("parquet")
    city = d / "city.geojson"
    cli("gen", "city", "--preset", "thesis-env1", "--seed", "1", "-o", city)
    files = {ext: d / f"runs.{ext}" for ext in ("csv", "parquet")}
    for path in files.values():
        cli(
            "batch", "--map", city, "--protocol", "random", "--runs", "32", "--seed", "5",
            "--max-time", "40", "--sweep", "sensor.range_m=10,20", "--out", path,
        )
    return files


def test_the_parquet_file_is_parquet_and_the_csv_is_not(runs):
    assert runs["parquet"].read_bytes()[:4] == b"PAR1"
    assert runs["csv"].read_text().startswith("sweep_param,sweep_value,index,")


def test_every_value_is_the_one_the_csv_text_parses_to(runs):
    frame = pd.read_parquet(runs["parquet"])
    with open(runs["csv"], newline="") as f:
        rows = list(csv.DictReader(f))
    assert list(frame.columns) == list(rows[0].keys())
    assert len(frame) == len(rows) == 64
    for k, row in enumerate(rows):
        for name, text in row.items():
            value = frame[name].iloc[k]
            if text == "":
                assert pd.isna(value), (k, name, value)
            elif name in TEXT:
                assert value == text, (k, name)
            else:
                # float(text) is the exact double the shortest round-trip text names.
                assert float(value) == float(text) or (math.isnan(value) and text == "NaN"), (
                    k, name, value, text)


def test_pandas_reads_the_parquet_as_the_csv(runs):
    from_parquet = pd.read_parquet(runs["parquet"])
    # A CSV has no types: its text columns are declared (a sweep value `10` is text, an
    # all-empty column would be guessed float); its floats parse to the Parquet's exactly.
    from_csv = pd.read_csv(runs["csv"], dtype={c: str for c in TEXT})
    pd.testing.assert_frame_equal(from_parquet, from_csv, check_exact=True)
    assert from_parquet["index"].dtype == "int64"
    assert from_parquet["time_s"].dtype == "float64"
    # Nulls where the CSV is empty: no collision on most runs, an obstacle on the others.
    obstacle = from_parquet["collision_obstacle"]
    assert obstacle.isna().any() and obstacle.notna().any()


def test_polars_reads_the_parquet_as_the_csv(runs):
    from_parquet = pl.read_parquet(runs["parquet"])
    expected = {
        name: pl.String if name in TEXT else pl.Int64 if name in INTEGER else pl.Float64
        for name in from_parquet.columns
    }
    assert dict(from_parquet.schema) == expected
    from_csv = pl.read_csv(runs["csv"], schema=expected)
    polars.testing.assert_frame_equal(from_parquet, from_csv, check_exact=True)
    assert from_parquet["collision_obstacle"].null_count() > 0
    assert from_parquet["scenario"].null_count() == 62
