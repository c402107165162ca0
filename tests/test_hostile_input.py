"""Hostile coefficient text and engine inputs fail fast with one robustyaw error (issue 16).

Each input below used to hang (killed after 60 s), recurse past Python's limit, or
raise a numpy/OverflowError. Each must now raise a :class:`RobustYawError` with a
one-line message, within a hard limit of memory and time. The cases run in one child
process whose address space is capped at its size after import plus 100 MB
(``RLIMIT_AS``) and whose every case has 5 s of CPU time (``ITIMER_PROF``: CPU time, so
other jobs on the machine cannot make a case run out of it); the test only reads what the
child reports, with a generous overall timeout (no timed assertion: the limits are hard
stops, not measurements).
"""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap

import pytest

CHILD = textwrap.dedent(r'''
    import json, resource, signal, sys, tempfile, tracemalloc, pathlib
    from robustyaw.errors import RobustYawError
    from robustyaw.family.expr import parse
    from robustyaw.family.parametric import ParametricFamily
    from robustyaw.region.robust import robust_region, robust_stability

    def vm_bytes():
        for line in open("/proc/self/status"):
            if line.startswith("VmSize:"):
                return int(line.split()[1]) * 1024
        return None

    NAMES = ("a", "b", "c", "d", "e", "f", "q")
    toml = pathlib.Path(tempfile.mkdtemp()) / "family.toml"
    toml.write_text('[family]\np0 = ["1", "(a+b+c+d+e+f+1)**32"]\n'
                    '[family.params]\n' + "".join(f'{n} = [1.0, 2.0]\n' for n in "abcdef"))
    q12 = [f"q{i}" for i in range(12)]
    cubic = ParametricFamily(["1", "a", "b", "1"], ["0", "0", "0", "1"], ["0", "0", "1", "0"],
                             params={"a": (1, 2), "b": (1, 2)})
    cases = {
        "exponent": lambda: parse("1e999999999", NAMES),
        "negative exponent": lambda: parse("1e-999999999*q", NAMES),
        "power of a sum": lambda: parse("(a+b+c+d+e+f+1)**32", NAMES),
        "power of a sum, from_toml": lambda: ParametricFamily.from_toml(toml),
        "999 parentheses": lambda: parse("(" * 999 + "1" + ")" * 999, NAMES),
        "1999 digits": lambda: parse("7" * 1999, NAMES),
        "1500 signs": lambda: parse("-" * 1500 + "1", NAMES),
        "tower of powers": lambda: parse("((((1e300**32)**32)**32)**32)", NAMES),
        # accepted as two terms; the dense tensor the Bernstein oracle needs is refused
        "12-parameter degree-32 tensor": lambda: robust_stability(ParametricFamily(
            ["*".join(f"{n}**32" for n in q12), "1"], params={n: (1, 2) for n in q12})),
        "gain window (0, 1e308)^2": lambda: robust_region(cubic, ((0, 1e308), (0, 1e308))),
    }
    base = vm_bytes()
    if base is not None:
        resource.setrlimit(resource.RLIMIT_AS, (base + 100 * 2**20, base + 100 * 2**20))
    out = {}

    def alarm(*_):
        raise TimeoutError("over 5 s of CPU time")

    signal.signal(signal.SIGPROF, alarm)
    for name, fn in cases.items():
        tracemalloc.start()
        signal.setitimer(signal.ITIMER_PROF, 5.0)
        try:
            fn()
            res = {"kind": "no error"}
        except RobustYawError as exc:
            res = {"kind": "robustyaw", "type": type(exc).__name__, "message": str(exc)}
        except BaseException as exc:
            res = {"kind": "other", "type": type(exc).__name__, "message": str(exc)[:200]}
        finally:
            signal.setitimer(signal.ITIMER_PROF, 0.0)
        res["peak_mb"] = tracemalloc.get_traced_memory()[1] / 2**20
        tracemalloc.stop()
        out[name] = res
    print(json.dumps({"capped": base is not None, "results": out}))
''')


@pytest.fixture(scope="module")
def results():
    proc = subprocess.run([sys.executable, "-c", CHILD], capture_output=True, text=True,
                          timeout=600)
    assert proc.returncode == 0, proc.stderr[-2000:]
    return json.loads(proc.stdout.strip().splitlines()[-1])


CASES = ["exponent", "negative exponent", "power of a sum", "power of a sum, from_toml",
         "999 parentheses", "1999 digits", "1500 signs", "tower of powers",
         "12-parameter degree-32 tensor", "gain window (0, 1e308)^2"]


@pytest.mark.parametrize("case", CASES)
def test_hostile_input_is_one_robustyaw_error_within_limits(results, case):
    res = results["results"][case]
    assert res["kind"] == "robustyaw", res
    assert "\n" not in res["message"] and len(res["message"]) < 400
    assert res["peak_mb"] < 100


def test_the_memory_cap_was_applied(results):
    assert results["capped"]        # Linux: /proc/self/status gives the address space


def test_ordinary_text_still_parses():
    from robustyaw.family.expr import parse

    p = parse("(a+1)**32 + 1e-300*b + 1e300", ("a", "b"))
    assert p.degrees() == (32, 1)
    assert parse("((((a))))", ("a",)) == parse("a", ("a",))


def test_robust_stability_does_not_blame_a_box_budget_when_no_box_was_tried():
    """Issue 16: the leading coefficient a^2 - a + 0.3 > 0 on [0, 1] (minimum 0.05), but
    its Bernstein bound on the whole box is -0.2: the engine's degree pre-check fails and
    no box is evaluated; the reason must say so, not "box budget ran out"."""
    from robustyaw.analyses.results import Verdict
    from robustyaw.family.parametric import ParametricFamily
    from robustyaw.region.robust import robust_stability

    fam = ParametricFamily(["a**2 - a + 0.3", "1", "1"], ["1", "0", "0"],
                           params={"a": (0.0, 1.0)}, gains=["k"])
    r = robust_stability(fam, [0.0])
    assert r.verdict is Verdict.NOT_CERTIFIED
    assert r.details["boxes_evaluated"] == 0
    assert "budget" not in r.details["reason"] and "no box" in r.details["reason"]


def test_robust_stability_with_a_degree_drop_member_is_a_robustyaw_answer():
    """A member on the box edge whose leading coefficient vanishes used to crash roots()."""
    from robustyaw.family.parametric import ParametricFamily
    from robustyaw.region.robust import robust_stability

    fam = ParametricFamily(["a", "1", "1"], ["1", "0", "0"], params={"a": (-1.0, 0.0)},
                           gains=["k"])
    r = robust_stability(fam, [1.0])
    assert r.verdict.value != "certified stable"
