"""Benchmarks behind ``sdc bench``.

Every module here that defines ``KEY`` (the ``--json`` key) and ``run(quick: bool) -> object``
(JSON-serialisable) and ``describe(result) -> str`` (readable lines) is one section of the report;
a new section is a new file.
"""
