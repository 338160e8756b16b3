"""NMEA sentences for the tests: a body with its $ and checksum (the XOR of its characters)."""


def sentence(body: str) -> str:
    cs = 0
    for ch in body:
        cs ^= ord(ch)
    return f"${body}*{cs:02X}"
