"""Reassembling STATUSTEXT messages that a sender split into chunks (common.xml STATUSTEXT).

Owns: turning received STATUSTEXT messages back into whole lines. id 0 is a
text in one message. A longer text is a series sharing a non-zero id with
chunk_seq 0, 1, ...; it ends with the first chunk shorter than the 50-character
field (a NUL inside it). Series are kept apart per sender (system, component).

Must not: do I/O.
"""
from __future__ import annotations

from mqshared.param_protocol import decode_param_id
from mqshared.statustext import TEXT_LEN


class TextAssembler:
    def __init__(self) -> None:
        self._parts: dict[tuple[int, int, int], dict[int, str]] = {}

    def feed(self, msg) -> str | None:
        """The whole text once ``msg`` completes one, else None."""
        text = decode_param_id(msg.text)
        if msg.id == 0:
            return text
        key = (msg.get_srcSystem(), msg.get_srcComponent(), msg.id)
        parts = self._parts.setdefault(key, {})
        parts[msg.chunk_seq] = text
        if len(text) == TEXT_LEN:
            return None
        del self._parts[key]
        return "".join(parts.get(i, "") for i in range(msg.chunk_seq + 1))

    def pending(self, system: int, component: int) -> list[str]:
        """Incomplete texts of a sender so far (for a reason that never got its last chunk)."""
        return ["".join(p[i] for i in sorted(p)) for (s, c, _), p in self._parts.items()
                if (s, c) == (system, component)]
