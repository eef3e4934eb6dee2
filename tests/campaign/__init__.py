"""Tests of dicpp.campaign."""
