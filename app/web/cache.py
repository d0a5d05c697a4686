"""A bounded cache of encoded answers: a run is a pure function of its request, so the same request gets the same bytes.

The key is a digest of the validated request as the model dumps it (defaults filled in, so ``?`` and
``?mass_kg=0.5`` are one entry) and of how the answer is encoded. Entries are kept least recently used
first out, within a total size; an answer larger than :attr:`ResponseCache.max_entry_bytes` is not kept.
"""

from __future__ import annotations

import hashlib
from collections import OrderedDict
from dataclasses import dataclass, field

import orjson
from pydantic import BaseModel

DIGEST_BYTES = 16  # 128 bits: no two requests of one process collide


@dataclass(frozen=True)
class CachedAnswer:
    """An encoded answer and what its response carries besides the body."""

    body: bytes
    media_type: str
    headers: tuple[tuple[str, str], ...]


@dataclass
class ResponseCache:
    """Encoded answers by request digest, at most ``max_bytes`` in all (0 turns the cache off)."""

    max_bytes: int
    max_entry_bytes: int
    entries: OrderedDict[bytes, CachedAnswer] = field(default_factory=OrderedDict)
    size: int = 0
    hits: int = 0
    misses: int = 0

    @staticmethod
    def key(request: BaseModel, *qualifiers: str) -> bytes:
        """The digest of a validated request and of how its answer is encoded (``qualifiers``)."""
        payload = orjson.dumps(request.model_dump(mode="json"), option=orjson.OPT_SORT_KEYS)
        return hashlib.blake2b(payload + "\0".join(qualifiers).encode(), digest_size=DIGEST_BYTES).digest()

    def get(self, key: bytes) -> CachedAnswer | None:
        """The answer stored under ``key``, if any (and count the hit or miss)."""
        answer = self.entries.get(key)
        if answer is None:
            self.misses += 1
            return None
        self.entries.move_to_end(key)
        self.hits += 1
        return answer

    def put(self, key: bytes, answer: CachedAnswer) -> None:
        """Keep ``answer`` under ``key``, dropping the least recently used answers to stay within ``max_bytes``."""
        size = len(answer.body)
        if self.max_bytes <= 0 or size > self.max_entry_bytes or key in self.entries:
            return
        self.entries[key] = answer
        self.size += size
        while self.size > self.max_bytes:
            _, dropped = self.entries.popitem(last=False)
            self.size -= len(dropped.body)
