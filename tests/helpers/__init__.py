"""Helpers shared by several test modules (not collected: no ``test_`` names here).

A test module never imports another test module (``tests/test_suite_rules.py`` checks it): code
two modules need lives here, and fixtures that many modules use live in ``tests/conftest.py``.
"""
