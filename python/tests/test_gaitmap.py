"""The Python package against the command line on the same inputs (counts, `list`, plan JSON),
its zero-copy words, its exceptions and plan validation. The CLI binary comes from
$GAITMAP_BIN, or the repository's target/{debug,release}/gaitmap."""

import json
import os
import signal
import subprocess
import threading
from pathlib import Path

import numpy as np
import pytest

import gaitmap

ROOT = Path(__file__).resolve().parents[2]
PART = str(ROOT / "data" / "part.csv")


def cli_binary():
    given = os.environ.get("GAITMAP_BIN")
    candidates = [Path(given)] if given else [ROOT / "target" / p / "gaitmap" for p in ("release", "debug")]
    found = [c for c in candidates if c.is_file()]
    assert found, f"no gaitmap binary at {candidates}: build it (cargo build) or set GAITMAP_BIN"
    return str(found[0])


def cli(*args):
    return subprocess.run([cli_binary(), *map(str, args)], check=True, capture_output=True, text=True).stdout


@pytest.fixture(scope="module")
def part(tmp_path_factory):
    """The bundled part at N = 120 with adhesion, by the CLI and by Python into files."""
    d = tmp_path_factory.mktemp("part")
    flags = ["--shape", PART, "--samples", "120", "--fingers", "3", "--mu", "0.3", "--adhesion", "1.5",
             "--radius", "7", "--backend", "cpu"]
    cli("generate", *flags, "-o", d / "cli.gmap")
    mf = gaitmap.generate(PART, samples=120, fingers=3, mu=0.3, adhesion=1.5, radius=7, backend="cpu",
                          path=d / "py.gmap")
    return d, mf


def test_generate_writes_the_cli_file_byte_for_byte(part):
    d, mf = part
    assert (d / "py.gmap").read_bytes() == (d / "cli.gmap").read_bytes()
    assert mf.path == d / "py.gmap"


def test_counts_params_and_contacts_are_the_cli_ones(part):
    d, mf = part
    stats = json.loads(cli("stats", d / "cli.gmap", "--json"))
    assert mf.counts == stats["counts"]
    assert mf.params == stats["params"]
    assert (mf.n, mf.fingers) == (stats["n"], stats["fingers"])
    assert mf.maps == ["M1", "M2", "M3", "D2", "D3"]
    assert {len(mf[m]) for m in mf.maps} == set(stats["counts"].values())
    c = mf.contacts
    assert set(c) == {"s", "x", "y", "nx", "ny", "reachable", "kappa"}
    assert c["x"].shape == (120,) and c["reachable"].dtype == np.bool_
    assert np.allclose(np.hypot(c["nx"], c["ny"]), 1.0)


@pytest.mark.parametrize("name", ["M2", "M3", "D3"])
def test_members_are_the_cli_list(part, name):
    d, mf = part
    listed = np.array([[int(v) for v in line.split()] for line in cli("list", d / "cli.gmap", "--map", name).splitlines()])
    members = mf[name].members()
    assert members.dtype == np.uint32 and members.shape == listed.shape
    assert (members == listed).all()
    assert mf[name].contains_many(members).all()  # uint32, as members() gives
    assert mf[name].contains_many(members.astype(np.int32)).all()
    with pytest.raises(ValueError, match="integer array"):
        mf[name].contains_many(members.astype(np.float64))


def test_membership_ranks_and_slices_agree(part):
    _, mf = part
    m2, m3, d3 = mf["M2"], mf["M3"], mf["D3"]
    i, j, k = (int(v) for v in m3.members()[len(m3) // 2])
    for t in [(i, j, k), (k, j, i), (j, k, i)]:
        assert m3.contains(t) and t in m3
    assert m3.unrank(m3.rank((k, i, j))) == [i, j, k]
    dense = m2.dense()
    assert dense.shape == (120, 120) and (dense == dense.T).all() and not dense.diagonal().any()
    assert dense.sum() == 2 * len(m2)
    fixed = m3.slice(fixed=k)
    assert fixed[i, j] and fixed[j, i]
    assert fixed.sum() == 2 * sum(1 for t in m3.members() if k in t)
    r = d3.members()[0]
    assert d3.slice(removed=int(r[2]))[r[0], r[1]]
    assert d3.contains((int(r[1]), int(r[0]), int(r[2])))
    # The words are the bits: bit b of the map is bit b % 32 of word b // 32.
    words = m3.words()
    assert m3.first_word == 0
    b = m3.rank((i, j, k))
    assert (int(words[b // 32]) >> (b % 32)) & 1 == 1


def rss_bytes():
    for line in open("/proc/self/status"):
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) * 1024
    raise AssertionError("no VmRSS")


def test_words_are_a_read_only_view_of_the_mapping_not_a_copy(tmp_path):
    path = tmp_path / "big.gmap"
    # D3 of N = 1000: 4.99e8 bits, 62 MB of words.
    cli("generate", "--shape", PART, "--samples", "1000", "--fingers", "3", "--mu", "0.3", "--radius", "7",
        "--backend", "cpu", "-o", path)
    mf = gaitmap.open(path, verify=False)
    before = rss_bytes()
    words = mf["D3"].words()
    assert words.nbytes > 60e6
    assert rss_bytes() - before < words.nbytes / 10, "the words were copied"
    assert words.base is mf, "the view's base is the map file, which holds the mapping"
    assert not words.flags.writeable and not words.flags.owndata
    with pytest.raises(ValueError):
        words[0] = 1
    for view in (words, words[::2]):
        with pytest.raises(ValueError):
            view.setflags(write=True)
    del mf
    assert int(words[-1]) >= 0  # the view keeps the mapping alive


def test_bad_inputs_raise_the_right_exceptions(tmp_path, part):
    d, mf = part
    with pytest.raises(FileNotFoundError):
        gaitmap.open(tmp_path / "missing.gmap")
    damaged = bytearray((d / "cli.gmap").read_bytes())
    damaged[-100] ^= 1
    (tmp_path / "damaged.gmap").write_bytes(bytes(damaged))
    with pytest.raises(ValueError, match="checksum"):
        gaitmap.open(tmp_path / "damaged.gmap")
    (tmp_path / "empty.gmap").write_bytes(b"")
    with pytest.raises(ValueError, match="truncated"):
        gaitmap.open(tmp_path / "empty.gmap")
    with pytest.raises(ValueError, match="--mu"):
        gaitmap.generate(PART, samples=60, fingers=3, mu=-1, radius=7)
    with pytest.raises(ValueError, match="--fingers"):
        gaitmap.generate(PART, samples=60, fingers=9, mu=0.3, radius=7)
    with pytest.raises(ValueError):
        gaitmap.generate(PART, samples=60, fingers=3, mu=0.3, radius=7, wext=(1, 2))
    with pytest.raises(ValueError):
        gaitmap.generate(PART, samples=60, fingers=3, mu=0.3, radius=7, backend="quantum")
    with pytest.raises(FileNotFoundError):
        gaitmap.generate(tmp_path / "no.csv", fingers=3, mu=0.3, radius=7)
    with pytest.raises(ValueError, match="is not a contact"):
        mf["M3"].contains((0, 1, 120))
    with pytest.raises(ValueError, match="repeats"):
        mf["M3"].contains((3, 3, 4))
    with pytest.raises(ValueError, match="takes 3"):
        mf["M3"].contains((1, 2))
    with pytest.raises(ValueError):
        mf["M3"].dense()
    with pytest.raises(KeyError):
        mf["M4"]
    with pytest.raises(KeyError):
        mf["Q1"]
    with pytest.raises(ValueError, match="samples="):
        gaitmap.generate("circle:10", fingers=3, mu=0.3, radius=1)
    # The output is never the polygon the shape is read from.
    polygon = tmp_path / "poly.csv"
    polygon.write_text((ROOT / "data" / "part.csv").read_text())
    with pytest.raises(ValueError, match="same file as the input"):
        gaitmap.generate(polygon, samples=60, fingers=3, mu=0.3, radius=7, path=polygon)
    assert polygon.read_text() == (ROOT / "data" / "part.csv").read_text()
    with pytest.raises(ValueError):
        gaitmap.plan(mf, 0)
    with pytest.raises(ValueError, match="not a gaitmap plan"):
        gaitmap.validate_plan("{}", mf)


def test_plans_are_the_cli_json_and_validate(part):
    d, mf = part
    mine = gaitmap.plan(mf, 220)
    theirs = json.loads(cli("plan", d / "cli.gmap", "--rotate", "220", "--json"))
    for p in (mine, theirs):
        del p["search"]["seconds"]
    assert mine == theirs
    assert gaitmap.validate_plan(mine, mf) == []
    assert gaitmap.validate_plan(json.dumps(mine), mf) == []
    forged = json.loads(json.dumps(mine))
    forged["steps"][0]["contacts"][0]["index"] = (forged["steps"][0]["contacts"][0]["index"] + 7) % mf.n
    assert gaitmap.validate_plan(forged, mf) != []
    on_demand = gaitmap.plan(mf, 220, on_demand=True)
    assert on_demand["totals"] == mine["totals"]


def test_sampled_contacts_generate_like_a_shape(tmp_path):
    contacts = gaitmap.sample("ellipsoid:10,7,5", 60, 1.0)
    assert contacts.solid and len(contacts) == 60
    assert set(contacts.columns) == {"x", "y", "z", "nx", "ny", "nz", "reachable"}
    contacts.to_csv(tmp_path / "e.csv")
    from_object = gaitmap.generate(contacts, fingers=3, mu=0.5, radius=1.0)
    from_csv = gaitmap.generate(tmp_path / "e.csv", fingers=3, mu=0.5, radius=1.0)
    assert from_object.counts["M3"] > 0
    assert from_object.path is None
    # The CSV drops the volume centroid, so the torque reference differs; the counts of a
    # solid without a load do not depend on it.
    assert from_object.counts == from_csv.counts
    with pytest.raises(ValueError, match="planar"):
        gaitmap.plan(from_object, 90)


def test_progress_is_reported_and_ctrl_c_interrupts(tmp_path):
    seen = []
    gaitmap.generate(PART, samples=60, fingers=3, mu=0.3, radius=7, progress=lambda d, t: seen.append((d, t)))
    assert seen and seen[-1][0] == seen[-1][1] and all(a[0] <= b[0] for a, b in zip(seen, seen[1:]))
    # Python's own Ctrl-C handler, even where the job runs with SIGINT ignored (a background job).
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    timer = threading.Timer(0.5, lambda: os.kill(os.getpid(), signal.SIGINT))
    reached = []
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            gaitmap.generate(PART, samples=900, fingers=3, mu=0.3, adhesion=1.5, radius=7, backend="reference",
                             path=tmp_path / "long.gmap", progress=lambda d, t: reached.append(d < t))
    finally:
        timer.cancel()
        signal.signal(signal.SIGINT, previous)
    assert all(reached), "the run was interrupted before its end"
    assert list(tmp_path.iterdir()) == [], "an interrupted generate leaves no file"


def test_a_callback_error_stops_generate_and_propagates(tmp_path):
    def fail(done, total):
        raise ZeroDivisionError("from the callback")

    with pytest.raises(ZeroDivisionError, match="from the callback"):
        gaitmap.generate(PART, samples=60, fingers=3, mu=0.3, radius=7, path=tmp_path / "x.gmap", progress=fail)
    assert list(tmp_path.iterdir()) == []


def test_the_gil_is_released_while_generating():
    ticks = []
    stop = threading.Event()

    def count():
        while not stop.is_set():
            ticks.append(1)
            stop.wait(0.01)

    t = threading.Thread(target=count)
    t.start()
    try:
        gaitmap.generate(PART, samples=400, fingers=3, mu=0.3, adhesion=1.5, radius=7, backend="cpu")
    finally:
        stop.set()
        t.join()
    assert len(ticks) > 5, "another thread ran while generate computed"


def test_help_explains_every_parameter_with_units():
    doc = gaitmap.generate.__doc__
    for word in ["contacts_or_shape", "fingers", "mu", "radius", "adhesion", "adhesion_model", "wext", "backend",
                 "path", "progress", "samples", "µm", "µN"]:
        assert word in doc, word
    assert "KeyboardInterrupt" in doc


def test_a_part_file_places_its_words(tmp_path, part):
    d, mf = part
    flags = ["--shape", PART, "--samples", "120", "--fingers", "3", "--mu", "0.3", "--adhesion", "1.5",
             "--radius", "7", "--backend", "cpu"]
    cli("generate", *flags, "--shard", "1/2", "-o", tmp_path / "p1.gmap")
    p = gaitmap.open(tmp_path / "p1.gmap")
    assert p.shard["index"] == 1 and p.shard["count"] == 2
    for name in ["M3", "D3"]:
        held, whole = p[name].words(), mf[name].words()
        first = p[name].first_word
        assert (held == whole[first:first + len(held)]).all()
    with pytest.raises(ValueError, match="gaitmap merge"):
        gaitmap.plan(p, 90)
