import sys
from pathlib import Path

# The examples are importable by the tests ("examples are tests").
sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "examples"))
