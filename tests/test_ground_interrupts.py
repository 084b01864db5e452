"""ground/interrupts.py: SIGINT and SIGTERM become KeyboardInterrupt, even where SIGINT was ignored."""
import os
import signal

import pytest

from ground.interrupts import signals_interrupt


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_a_signal_interrupts_the_command_and_the_old_handlers_come_back(sig):
    before_int = signal.signal(signal.SIGINT, signal.SIG_IGN)        # as for a script's `cmd &`
    before_term = signal.getsignal(signal.SIGTERM)
    try:
        with pytest.raises(KeyboardInterrupt):
            with signals_interrupt():
                os.kill(os.getpid(), sig)         # the handler runs before the next line
                pytest.fail("the signal did not interrupt")
        assert signal.getsignal(signal.SIGINT) is signal.SIG_IGN
        assert signal.getsignal(signal.SIGTERM) is before_term
    finally:
        signal.signal(signal.SIGINT, before_int)
