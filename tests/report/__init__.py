"""Tests of dicpp.report."""
