"""The long calls (docs/python.md "Errors"): hrc.experiment and hrc.fit stop within 0.5 s of Ctrl-C with
KeyboardInterrupt, timed on a subprocess sent SIGINT."""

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
    subprocess.run([HRC, "experiment", "--participants", "196", "--seed", "2", "--choices", str(path)], check=True,
                   capture_output=True)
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
