"""Participant codes (DESIGN §15): about 40 random bits people can read aloud and type.

A code is 8 characters from an alphabet without look-alikes (no 0/O, no 1/I/L), shown as
two groups of four ("K7QX-M3TD"); case, spaces and dashes do not matter when typed. Only a
salted hash is stored, so a copied `participants.json` opens nobody's session.

The hash, and why it is built in two steps: a typed code must be compared with every
participant (the code alone says who it is). One `hashlib.scrypt` per participant, each with
its own salt, makes a check grow with the study (at 2 ms each, 0.4 s at 200 participants,
seconds on a busy machine) and a door slower than its one second. So the code is stretched
once, with the study's scrypt salt and cost (`CodeKey`: n 2**13, r 8, p 1, 8 MiB, ~25 ms
here), and each participant's hash is an HMAC-SHA256 of that stretched key with the
participant's own salt: a check is one scrypt plus microseconds per participant. The cost
of guessing from a stolen file is one scrypt per guess for all participants at once:
31**8 ≈ 2**39.6 codes, about 3 core-years to find anybody's, ~700 to find a given one's;
at the door, guessing is stopped by the shared wrong-code limit instead.
Two participants drawing the same code is left to chance (at 200 participants about 2 in
100 million).
"""

from __future__ import annotations

import hashlib
import hmac
import secrets

from pydantic import BaseModel, ConfigDict, Field

CODE_ALPHABET = "ABCDEFGHJKMNPQRSTUVWXYZ23456789"
"""31 characters: the letters but I, L and O, and the digits but 0 and 1."""

CODE_LENGTH = 8
"""Characters per code: 31**8 ≈ 8.5e11 codes, about 39.6 bits."""

SCRYPT_N = 2**13
"""scrypt's CPU/memory cost of a new study (see the module docstring for why)."""
SCRYPT_R = 8
"""scrypt's block size."""
SCRYPT_P = 1
"""scrypt's parallelism."""
SALT_BYTES = 16
"""Length of a salt."""
MAX_TYPED = 64
"""Characters of a typed code that are hashed (a code has 8; a pasted book costs no more)."""


class CodeKey(BaseModel):
    """How a study stretches its codes: scrypt's salt and cost, stored with the hashes so
    that a study made with other costs still checks its codes."""

    model_config = ConfigDict(frozen=True, extra="forbid", use_attribute_docstrings=True)

    salt: str = Field(pattern=r"^[0-9a-f]{16,128}$")
    """The study's scrypt salt, hex."""
    n: int = Field(ge=2, le=2**20)
    """scrypt's cost (a power of two)."""
    r: int = Field(ge=1, le=64)
    """scrypt's block size."""
    p: int = Field(ge=1, le=16)
    """scrypt's parallelism."""

    @classmethod
    def new(cls) -> CodeKey:
        """A fresh key with a random salt and this program's cost."""
        return cls(salt=new_salt(), n=SCRYPT_N, r=SCRYPT_R, p=SCRYPT_P)

    def stretch(self, typed: str) -> bytes:
        """The code (any typed form: it is normalised) stretched by scrypt, 32 bytes."""
        return hashlib.scrypt(
            normalise_code(typed)[:MAX_TYPED].encode("utf-8"),
            salt=bytes.fromhex(self.salt),
            n=self.n,
            r=self.r,
            p=self.p,
            maxmem=256 * 1024 * 1024,
            dklen=32,
        )


def new_code() -> str:
    """A fresh random code in its shown form, 'ABCD-EFGH' (the `secrets` module)."""
    raw = "".join(secrets.choice(CODE_ALPHABET) for _ in range(CODE_LENGTH))
    return shown_code(raw)


def shown_code(code: str) -> str:
    """`code` (normalised) as two groups of four: 'ABCDEFGH' → 'ABCD-EFGH'."""
    half = CODE_LENGTH // 2
    return f"{code[:half]}-{code[half:]}"


def normalise_code(text: str) -> str:
    """What a person typed, as a code is compared: upper case, spaces and dashes removed.

    Other characters are kept (and then match nothing): a typed 'O' is not silently read as
    '0', so what matches is exactly what was printed.
    """
    kept = "".join(ch for ch in str(text) if not ch.isspace() and ch not in "-‐‑‒–—")
    return kept.upper()


def new_salt() -> str:
    """A fresh random salt, hex."""
    return secrets.token_hex(SALT_BYTES)


def participant_hash(stretched: bytes, salt: str) -> str:
    """A participant's stored hash: HMAC-SHA256 of their salt keyed by the stretched code."""
    return hmac.new(stretched, bytes.fromhex(salt), hashlib.sha256).hexdigest()


def hash_matches(stretched: bytes, salt: str, code_hash: str) -> bool:
    """True if the stretched code gives `code_hash` with `salt`; compared in constant time."""
    return hmac.compare_digest(participant_hash(stretched, salt), code_hash)


def well_formed(typed: str) -> bool:
    """True if `typed`, normalised, could be a code (right length and alphabet).

    Not used to skip the hashing (every try costs the same); a door may use it to say
    "a code has 8 letters and digits" before anything is counted.
    """
    code = normalise_code(typed)
    return len(code) == CODE_LENGTH and all(ch in CODE_ALPHABET for ch in code)
