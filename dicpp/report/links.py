"""Where the report's pages point to each other: one spelling of a page and its anchors.

The evidence page (`dicpp.report.evidence`) owns the thesis's anomalies; the other
pages link to its section rather than handling them again.

>>> f"{EVIDENCE_PAGE}#{ANOMALIES_ANCHOR}"
'evidence.md#the-thesiss-anomalies-in-one-place'
"""

from __future__ import annotations

__all__ = ["ANOMALIES_ANCHOR", "ANOMALIES_TITLE", "EVIDENCE_PAGE"]

#: The evidence page's file name in the report folder.
EVIDENCE_PAGE = "evidence.md"
#: The title of its anomalies section, and that title's anchor (GitHub's and MkDocs'
#: slug: lower case, the apostrophe dropped, spaces to hyphens).
ANOMALIES_TITLE = "The thesis's anomalies in one place"
ANOMALIES_ANCHOR = ANOMALIES_TITLE.lower().replace("'", "").replace(" ", "-")
