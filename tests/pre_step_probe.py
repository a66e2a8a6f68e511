"""A probe in the contact element's pre-step, shared by the tests that read Exudyn's state at every
solver step (test_rejected_step_impulse, test_run_state_time).

:func:`record_pre_step` wraps ``exurail.mbs.contact.pre_step_hooks`` (with pytest's
``monkeypatch``, so it is undone after the test): the first time a system's hook list is made,
one hook is appended that calls ``probe(mbs, dispatch)`` at every pre-step and appends what it
returns to the list returned. ``dispatch`` is the system's pre-step dispatcher (its
``contacts``: the contact elements, each with its ``wheelsets``). The hook returns True (the
step goes on)."""


def record_pre_step(monkeypatch, probe) -> list:
    """Record ``probe(mbs, dispatch)`` at every pre-step of the systems built from now on.

    Parameters
    ----------
    monkeypatch : pytest.MonkeyPatch
        the test's fixture (the wrapper is removed after the test)
    probe : callable
        ``probe(mbs, dispatch)`` -> the row to record (called before each solver step, also
        each repeated attempt of a rejected step)

    Returns
    -------
    list
        the rows, one per pre-step call, filled while the system is solved
    """
    import exurail.mbs.contact as contact

    seen = []
    orig = contact.pre_step_hooks

    def hooks(mbs):
        d = orig(mbs)
        if not getattr(d, "_test_hook", False):
            d._test_hook = True

            def hook(mbs_, t):
                seen.append(probe(mbs_, d))
                return True
            d.hooks.append(hook)
        return d
    monkeypatch.setattr(contact, "pre_step_hooks", hooks)
    return seen
