"""Tests of dicpp.io."""
