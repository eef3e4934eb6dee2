"""The test suite of dicpp, one folder per subpackage.

A package, so that its modules have unique names (tests.io.conftest and
tests.report.conftest do not clash) and import shared test code by path:
``from tests.maps import hand_env``. pytest's default ``prepend`` import mode puts the
repository root (the first folder above without an ``__init__.py``) on ``sys.path``;
no test relies on its own folder being there.
"""
