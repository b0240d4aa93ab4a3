"""Participant codes (DESIGN §15): about 40 random bits people can read aloud and type.

A code is 8 characters from an alphabet without look-alikes (no 0/O, no 1/I/L), shown as
two groups of four ("K7QX-M3TD"); case, spaces and dashes do not matter when typed. Only a
salted `hashlib.scrypt` hash is stored, so a copied `participants.json` does not open
anybody's session.

Cost: a typed code is checked against every participant (the code alone says who it is),
each with its own salt, so one check costs one scrypt per participant. `SCRYPT_N` = 2**10
(r 8, p 1: 1 MiB of memory) takes about 1.5-2.5 ms here: a check is ~40 ms at 24
participants and ~0.4 s at 200, inside the door's one second to the first game. Guessing
at the door is stopped by the shared wrong-code limit, not by the hash; the hash makes a
stolen file expensive: 31**8 ≈ 2**39.6 codes x ~2 ms ≈ 35 years per participant per core.
"""

from __future__ import annotations

import hashlib
import hmac
import secrets

CODE_ALPHABET = "ABCDEFGHJKMNPQRSTUVWXYZ23456789"
"""31 characters: the letters but I, L and O, and the digits but 0 and 1."""

CODE_LENGTH = 8
"""Characters per code: 31**8 ≈ 8.5e11 codes, about 39.6 bits."""

SCRYPT_N = 2**10
"""scrypt's CPU/memory cost (see the module docstring for why this value)."""
SCRYPT_R = 8
"""scrypt's block size."""
SCRYPT_P = 1
"""scrypt's parallelism."""
HASH_BYTES = 32
"""Length of a stored hash."""
SALT_BYTES = 16
"""Length of a participant's salt."""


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


def hash_code(code: str, salt: str) -> str:
    """The stored hash of `code` (any form: it is normalised) with `salt` (hex), hex."""
    return hashlib.scrypt(
        normalise_code(code).encode("utf-8"),
        salt=bytes.fromhex(salt),
        n=SCRYPT_N,
        r=SCRYPT_R,
        p=SCRYPT_P,
        dklen=HASH_BYTES,
    ).hex()


def code_matches(typed: str, salt: str, code_hash: str) -> bool:
    """True if `typed` hashes to `code_hash` with `salt`; compared in constant time."""
    return hmac.compare_digest(hash_code(typed, salt), code_hash)


def well_formed(typed: str) -> bool:
    """True if `typed`, normalised, could be a code (right length and alphabet).

    Not used to skip the hashing (every try costs the same); callers may use it to say
    "a code has 8 letters and digits" before anything is counted.
    """
    code = normalise_code(typed)
    return len(code) == CODE_LENGTH and all(ch in CODE_ALPHABET for ch in code)
