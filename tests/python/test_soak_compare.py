"""scripts/soak_compare.py: the paired comparison of two soak tables (`soak --table`)."""
import pathlib
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parents[2]
SCRIPT = ROOT / "scripts" / "soak_compare.py"
HEADER = "seed\tquads\tbest_bin_pct\tmean_qeas\tmax_qeas\tmin_sj\tmax_aspect\tirregular_pct\tms"


def table(path, rows):
    lines = [HEADER] + ["\t".join(str(v) for v in r) for r in rows]
    path.write_text("\n".join(lines) + "\n")
    return path


def row(seed, best=70.0, max_qeas=0.4, aspect=5.0):
    return (seed, 800, best, 0.14, max_qeas, 0.7, aspect, 5.0, 30.0)


def compare(tmp_path, old, new, *flags):
    a = table(tmp_path / "old.tsv", old)
    b = table(tmp_path / "new.tsv", new)
    return subprocess.run([sys.executable, str(SCRIPT), *flags, str(a), str(b)],
                          capture_output=True, text=True)


def test_noise_within_the_tolerances_passes(tmp_path):
    old = [row(s, best=70.0 + (s % 3)) for s in range(50)]
    # Seed by seed up and down by 0.5 points: the mean does not move.
    new = [row(s, best=70.0 + (s % 3) + (0.5 if s % 2 else -0.5)) for s in range(50)]
    r = compare(tmp_path, old, new)
    assert r.returncode == 0, r.stdout
    assert r.stdout.strip().endswith("PASS")


def test_a_mean_loss_beyond_the_tolerance_fails_on_that_figure(tmp_path):
    old = [row(s) for s in range(50)]
    new = [row(s, best=69.8, aspect=5.0 + (0.2 if s % 5 == 0 else 0.0)) for s in range(50)]
    r = compare(tmp_path, old, new)
    assert r.returncode == 1
    last = r.stdout.strip().splitlines()[-1]
    assert last.startswith("FAIL")
    assert "best_bin_pct" in last  # -0.2 points against a tolerance of 0.1
    assert "max_aspect" not in last  # +0.04 on average, within 0.05


def test_a_seed_that_no_longer_meshes_fails(tmp_path):
    old = [row(s) for s in range(10)]
    r = compare(tmp_path, old, old[:-1])
    assert r.returncode == 1
    assert "meshed before, not now: [9]" in r.stdout


def test_same_ignores_the_time_only(tmp_path):
    old = [row(s) for s in range(10)]
    slower = [r[:-1] + (r[-1] + 7.0,) for r in old]
    r = compare(tmp_path, old, slower, "--same")
    assert r.returncode == 0, r.stdout
    assert r.stdout.strip().endswith("SAME on every figure but ms")


def test_same_lists_a_seed_whose_figure_moved_in_the_last_digit(tmp_path):
    old = [row(s) for s in range(10)]
    new = [row(s, max_qeas=0.4001 if s == 3 else 0.4) for s in range(10)]
    r = compare(tmp_path, old, new, "--same")
    assert r.returncode == 1
    assert "seed 3: max_qeas 0.4 -> 0.4001" in r.stdout
    assert r.stdout.strip().endswith("DIFFERENT on 1")


def test_same_fails_on_a_seed_meshed_by_one_side_only(tmp_path):
    old = [row(s) for s in range(10)]
    r = compare(tmp_path, old[:-1], old, "--same")
    assert r.returncode == 1
    assert "seed 9: meshed in new only" in r.stdout
