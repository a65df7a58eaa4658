"""Chapter 1 comparisons whose verdict is "differs" (issue 17): none, the counts agree."""

KNOWN: dict[str, str] = {}
KNOWN_FAST: dict[str, str] = {}
