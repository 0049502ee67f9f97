"""Motion handles end with a typed failure: the kind they were given, the first one set."""

from tracer_bt.robots.handles import Handle, failed

from tracer_bt.failures import Failure, FailureKind


def test_handles_end_with_the_kind_they_were_given():
    h = Handle("move", 1.0)
    assert (h.failure, h.error) == (None, None)
    h.finish("gripper did not close", FailureKind.TIMEOUT)
    assert h.failure == Failure(FailureKind.TIMEOUT, "gripper did not close")
    assert h.error == "gripper did not close" and h.progress < 1.0
    h.finish(Failure(FailureKind.FAULT, "later"))  # the first failure stays
    assert h.failure.kind is FailureKind.TIMEOUT
    refused = failed("set_gripper", "unknown arm 'lft'")
    assert refused.done and refused.failure.kind is FailureKind.REFUSED
    cancelled = Handle("move", 1.0)
    cancelled.cancel()
    assert cancelled.done and cancelled.failure == Failure(FailureKind.CANCELLED, "cancelled")
    done = Handle("move", 1.0)
    done.finish()
    assert done.failure is None and done.progress == 1.0
