"""A board in the loop: :class:`Board`, the link to a board, and :class:`BoardError`.

``Board(port)`` opens the link (a serial device at ``baud``, default 921600, or
``"tcp:HOST:PORT"``: the QEMU board that ``scripts/board-sim`` starts) and shakes hands; a
board speaking another protocol is refused, both versions named. The protocol is the Rust
host client's (``twinworm-link``, through ``twinworm_lab::board``); nothing of it is spoken
in Python.

A ``Board`` goes wherever a :class:`pytwinworm.Plant` goes in :func:`pytwinworm.simulate`
(one supervised move on the board), :func:`pytwinworm.identify` (the identification
experiments, each a job on the board) and :func:`pytwinworm.run_table` (Table 1, every move
on the board); the results are the same types. Its own methods are those of ``twinworm board``:
``info``, :meth:`~Board.status`, :attr:`~Board.settings`, :meth:`~Board.configure` (the
laboratory's design for an identified model, and why), :meth:`~Board.save`,
:meth:`~Board.clear_fault`, :meth:`~Board.move`, and, on a simulated board only,
:meth:`~Board.select_plant`. Long calls release the GIL; a Ctrl-C stops a sequence of jobs
between two of them, the board idle.

>>> import pytwinworm as tw
>>> with tw.Board("tcp:127.0.0.1:4444") as b:              # doctest: +SKIP
...     b.select_plant("rigid", seed=1)
...     model = tw.identify(b, quick=True).model
...     chosen = b.configure(model)
...     t = tw.simulate(b, None, target=1.0)

Every failure of the board or its link raises :class:`BoardError` (an ``OSError``) with the
Rust error's message, which names what was happening.
"""

from __future__ import annotations

from ._pytwinworm import Board, BoardError

__all__ = ["Board", "BoardError"]
