"""The validation cases of `benchmarks/validate.py`, one module each; `report` holds their
records and writes the report, `scenes` loads and solves the demo scenes they start from."""
