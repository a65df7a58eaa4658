"""Chapter 2 comparisons whose verdict is "differs" (issue 17): none; the chapter's identities
(Eq. 2.24, 2.25, 2.33) hold to machine precision in fast and full mode."""

KNOWN: dict[str, str] = {}
KNOWN_FAST: dict[str, str] = {}
