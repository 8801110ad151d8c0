"""The docstrings state the ranges the bindings really accept, and the errors
read well (review item 14).

Found by review: SqdTracker's docstring said com_height "> 0", dt "> 0",
beta ">= 0" while the core accepts [0.001, 1000], [1e-6, 10], [0, 1e12];
max_iterations=-1 reported "outside [0, 2**63 - 1]" but 0 "outside [1, inf]";
com_height=1e300 printed 301 digits; a NaN scalar read "element 0 is not".

The ranges are read from the docstrings themselves (``name: ... in [a, b]``)
and probed at both bounds, so a docstring and the runtime cannot drift apart
without this failing.
"""

import inspect
import math
import re

import numpy as np
import pytest
import sqd

_V = np.full(11, 0.1)
_P = np.zeros(11)

#: name -> (callable taking keyword overrides, docstring, float keywords whose
#: range the docstring must state).
CALLS = {
    "SqdTracker": (
        lambda **kw: sqd.SqdTracker(_V, _P, **{"com_height": 0.8, "dx": 0.01, **kw}),
        sqd.SqdTracker.__doc__,
        {"com_height", "dx", "beta", "eps", "g", "dt", "kv", "kzmp", "max_speed_error", "max_zmp_error"},
    ),
    "local_optimization": (
        lambda **kw: sqd.local_optimization(_P, _V, **{"com_height": 0.8, "dx": 0.01, **kw}),
        sqd.local_optimization.__doc__,
        {"com_height", "dx", "beta", "eps", "g"},
    ),
    "optimize_pattern": (
        lambda **kw: sqd.optimize_pattern(_P, _V, **{"com_height": 0.8, "dx": 0.01, "max_iter": 0, **kw}),
        sqd.optimize_pattern.__doc__,
        {"com_height", "dx", "beta", "eps", "g"},
    ),
    "previewed_zmp": (
        lambda **kw: sqd.previewed_zmp(_V, _P, _P, **{"k": 0, "t_k": 0.0, "v_k": 0.1, "t_now": 0.0,
                                                      "com_height": 0.8, "dx": 0.01, "horizon": 0.1, **kw}),
        sqd.previewed_zmp.__doc__,
        {"com_height", "dx", "beta", "eps", "g", "t_k", "t_now"},
    ),
}

_NUM = r"-?\d+(?:\.\d+)?(?:e-?\d+)?"
_RANGE = rf"in ([\[(])({_NUM}), ({_NUM})([\])])"


def documented_ranges(doc):
    """{name: (lo, hi, lo_open, hi_open)} from the Args section of `doc`:
    ``name: ... in [a, b]`` entries and, in an entry naming several
    parameters, ``name (unit) in [a, b]``."""
    args = doc.split("Args:", 1)[1].split("Raises:", 1)[0].split("Returns:", 1)[0]
    entries = re.split(r"\n    (?=[\w, ]+: )", "\n" + args)
    out = {}
    for entry in entries:
        head, _, body = entry.strip().partition(": ")
        body = " ".join(body.split())
        if "," in head:
            found = re.findall(rf"(\w+)(?: \([^)]*\))? {_RANGE}", body)
        else:
            found = [(head, *m) for m in re.findall(_RANGE, body)][:1]
        for name, lb, lo, hi, rb in found:
            out[name] = (float(lo), float(hi), lb == "(", rb == ")")
    return out


def _error(call, name, value):
    """The InvalidInputError message `call(name=value)` raises, or None."""
    try:
        call(**{name: value})
    except sqd.InvalidInputError as e:
        return str(e)
    return None


def _rejects(call, name, value):
    message = _error(call, name, value)
    return message is not None and message.startswith(f"`{name}`")


@pytest.mark.parametrize("which", list(CALLS))
def test_the_documented_ranges_are_the_accepted_ones(which):
    call, doc, expected = CALLS[which]
    ranges = documented_ranges(doc)
    assert expected <= set(ranges), f"{which}: no documented range for {expected - set(ranges)}"
    for name, (lo, hi, lo_open, hi_open) in ranges.items():
        if name not in expected:
            continue
        # Just inside and just outside each bound (one ulp).
        inside_lo, outside_lo = (math.nextafter(lo, math.inf), lo) if lo_open else (lo, math.nextafter(lo, -math.inf))
        inside_hi, outside_hi = (math.nextafter(hi, -math.inf), hi) if hi_open else (hi, math.nextafter(hi, math.inf))
        assert not _rejects(call, name, inside_lo), f"{which}: {name} = {inside_lo!r} refused"
        assert not _rejects(call, name, inside_hi), f"{which}: {name} = {inside_hi!r} refused"
        assert _rejects(call, name, outside_lo), f"{which}: {name} = {outside_lo!r} accepted"
        assert _rejects(call, name, outside_hi), f"{which}: {name} = {outside_hi!r} accepted"
        # The bounds in the message are the documented ones, in short form.
        message = _error(call, name, 1e300)
        assert message is not None and message.startswith(f"`{name}` = 1e300 is outside"), message
        assert re.search(r"\d{17}", message) is None, message  # no 300-digit numbers


def test_max_iterations_reports_one_range():
    """0 and -1 used to report different ranges ([1, inf] and [0, 2**63 - 1])."""
    for bad in (0, -1, 2**63):
        with pytest.raises(sqd.InvalidInputError) as info:
            sqd.SqdTracker(_V, _P, com_height=0.8, dx=0.01, max_iterations=bad)
        assert str(info.value) == f"`max_iterations` = {bad} is outside [1, 2**63 - 1]"
    assert "[1, 2**63 - 1]" in sqd.SqdTracker.__doc__
    sqd.SqdTracker(_V, _P, com_height=0.8, dx=0.01, max_iterations=1)


def _float_keywords(func):
    """Keyword-only parameters of `func` whose default is a float."""
    params = inspect.signature(func).parameters.values()
    return [p.name for p in params if p.kind is p.KEYWORD_ONLY and isinstance(p.default, float)]


def _tracker():
    return sqd.SqdTracker(_V, _P, com_height=0.8, dx=0.01)


_ROBOT = []


def _plan_walk(**kw):
    if not _ROBOT:
        _ROBOT.append(sqd.Robot.default())
    return sqd.plan_walk(_ROBOT[0], **kw)


#: (label, call taking one keyword, its float keywords): every float keyword of
#: these bindings, found from their signatures, plus those defaulting to None.
FLOAT_PARAMS = [
    ("SqdTracker", CALLS["SqdTracker"][0], _float_keywords(sqd.SqdTracker) + ["com_height"]),
    ("local_optimization", CALLS["local_optimization"][0], _float_keywords(sqd.local_optimization) + ["com_height"]),
    ("optimize_pattern", CALLS["optimize_pattern"][0], _float_keywords(sqd.optimize_pattern) + ["com_height"]),
    ("previewed_zmp", CALLS["previewed_zmp"][0],
     _float_keywords(sqd.previewed_zmp) + ["com_height", "t_k", "v_k", "t_now"]),
    ("sagittal_commands", sqd.sagittal_commands, _float_keywords(sqd.sagittal_commands)),
    ("preview_gains", lambda **kw: sqd.preview_gains(**{"com_height": 0.8, **kw}),
     _float_keywords(sqd.preview_gains) + ["com_height"]),
    ("PreviewController", lambda **kw: sqd.PreviewController(**{"com_height": 0.8, **kw}),
     ["com_height", "dt", "horizon", "qe", "r", "g"]),
    ("plan_walk", _plan_walk, _float_keywords(sqd.plan_walk) + ["com_height"]),
    ("SqdTracker.previewed_zmp", lambda horizon: _tracker().previewed_zmp(_P, horizon=horizon), ["horizon"]),
]
_CASES = [(label, call, name) for label, call, names in FLOAT_PARAMS for name in names]


def test_every_binding_has_float_keywords():
    # Guards the discovery: a signature that lost its text would find none.
    for label, _, names in FLOAT_PARAMS:
        assert len(names) >= 1, label
    assert len(_CASES) >= 50


@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf], ids=["nan", "inf", "-inf"])
@pytest.mark.parametrize("label,call,name", _CASES, ids=[f"{label}-{name}" for label, _, name in _CASES])
def test_a_non_finite_scalar_is_named_as_a_scalar(label, call, name, value):
    """Not "`dx` must be finite, but element 0 is not": the parameter and the
    value, as Python writes it."""
    with pytest.raises(sqd.InvalidInputError) as info:
        call(**{name: value})
    assert str(info.value) == f"`{name}` must be finite, got {value!r}", label


@pytest.mark.parametrize("call,name", [
    (lambda v: _tracker().set_zmp_command_range((v, 0.1)), "zmp_command_range.lo"),
    (lambda v: _tracker().set_zmp_command_range((-0.1, v)), "zmp_command_range.hi"),
    (lambda v: sqd.PreviewController(com_height=0.8, horizon=0.01).step(np.zeros(6), zmp_range=(v, 0.1)),
     "zmp_range.lo"),
    (lambda v: sqd.PreviewController(com_height=0.8, horizon=0.01).step(np.zeros(6), zmp_range=(-0.1, v)),
     "zmp_range.hi"),
], ids=["tracker-lo", "tracker-hi", "controller-lo", "controller-hi"])
def test_a_non_finite_range_bound_is_named(call, name):
    with pytest.raises(sqd.InvalidInputError) as info:
        call(math.nan)
    assert str(info.value) == f"`{name}` must be finite, got nan"


def test_an_array_element_is_still_named_with_its_index():
    v = _V.copy()
    v[3] = math.nan
    with pytest.raises(sqd.InvalidInputError, match="element 3"):
        sqd.local_optimization(_P, v, com_height=0.8, dx=0.01)
