"""Chapter 8 comparisons whose verdict is "differs", and why (issue 17).

Every Chapter 8 check (Tables 8.2-8.4) agrees with the printed numbers, fast or full.
"""

KNOWN: dict[str, str] = {}

KNOWN_FAST: dict[str, str] = {}
