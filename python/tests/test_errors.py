"""The exception tree of DESIGN.md §2."""

import sqd


def test_exception_tree():
    assert issubclass(sqd.SqdError, Exception)
    assert issubclass(sqd.InvalidInputError, sqd.SqdError)
    assert issubclass(sqd.InvalidInputError, ValueError)
    for cls in (sqd.UrdfError, sqd.RiccatiError, sqd.PatternFileError, sqd.LogError, sqd.SimulationError):
        assert issubclass(cls, sqd.SqdError)
        assert not issubclass(cls, ValueError)
