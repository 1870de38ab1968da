"""The deadline of a bounded synthesis call."""


class Timeout(Exception):
    """The deadline passed (internal to :mod:`mrsynth.bounded`: the driver turns it into a result
    flagged ``stats['timed_out']``)."""
