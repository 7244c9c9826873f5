"""The long calls (docs/python.md "Errors"): hrc.experiment and hrc.fit stop within 0.5 s of Ctrl-C with
KeyboardInterrupt, timed on a subprocess sent SIGINT; and hrc.experiment(choices=...) writes the table that
hrc experiment --choices writes, byte for byte."""

import os
import signal
import subprocess
import sys
import time

import pytest

import hrc

HRC = os.environ["HRC_BINARY"]

# Each runs for many seconds unless stopped; "go" is printed when the long call starts.
LONG_CALLS = {
    "experiment": "hrc.experiment(participants=3000, jobs=2, dataframe=False)",
    "experiment with a Python policy": """
class Watcher:
    def on_observation(self, context, previous, current):
        context.done(0)
hrc.experiment(participants=1000, jobs=2, dataframe=False, policy=Watcher())""",
    "fit": "hrc.fit(CHOICES, model='all', random_effects=True, quadrature_nodes=200)",
}


@pytest.fixture(scope="module")
def choices(tmp_path_factory):
    # A choices table the population fit takes seconds on (about 4 s of CPU).
    path = tmp_path_factory.mktemp("choices") / "choices.csv"
    hrc.experiment(participants=196, seed=2, dataframe=False, choices=path)
    return str(path)


@pytest.mark.parametrize("call", sorted(LONG_CALLS))
def test_ctrl_c_stops_a_long_call_within_half_a_second(call, choices):
    code = "import hrc\nCHOICES = %r\nprint('go', flush=True)\n%s\n" % (choices, LONG_CALLS[call])
    p = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert p.stdout.readline().strip() == "go"
        time.sleep(1.0)  # well into the call
        assert p.poll() is None, "the call ended before the signal: it is too short to test"
        sent = time.perf_counter()
        p.send_signal(signal.SIGINT)
        _, err = p.communicate(timeout=30)
        took = time.perf_counter() - sent
    finally:
        p.kill()
        p.wait()
    assert err.strip().splitlines()[-1] == "KeyboardInterrupt", err
    assert took < 0.5, "%s stopped %.2f s after SIGINT" % (call, took)


@pytest.mark.parametrize("settings", [
    dict(participants=8, seed=3),
    dict(participants=3, seed=5, design="all", human="boltzmann", jobs=2),
], ids=["paper", "all, boltzmann, 2 threads"])
def test_experiment_writes_the_choices_table_of_hrc_experiment(settings, tmp_path):
    mine, theirs = tmp_path / "mine.csv", tmp_path / "theirs.csv"
    rows = hrc.experiment(dataframe=False, choices=mine, **settings)
    args = [a for k, v in settings.items() for a in ("--" + k.replace("_", "-"), str(v))]
    subprocess.run([HRC, "experiment", *args, "--choices", str(theirs)], check=True, capture_output=True)
    assert mine.read_bytes() == theirs.read_bytes()
    assert mine.read_text().count("\n") > len(rows)  # a header and several decisions a trial
    # The table is what fit reads, and the rows are those without it.
    assert rows == hrc.experiment(dataframe=False, **settings)
    assert hrc.fit(str(mine))["models"][0]["model"] == "blind"


def test_a_choices_file_that_cannot_be_written_is_refused_before_any_trial(tmp_path):
    with pytest.raises(hrc.InputError, match="cannot open the choices file for writing"):
        hrc.experiment(participants=1, dataframe=False, choices=tmp_path / "no-such-folder" / "c.csv")
    with pytest.raises(hrc.ArgumentTypeError, match="choices: 3 is not a path"):
        hrc.experiment(participants=1, dataframe=False, choices=3)
    with pytest.raises(hrc.ParameterError, match="choices: the path is empty"):
        hrc.experiment(participants=1, dataframe=False, choices="")
