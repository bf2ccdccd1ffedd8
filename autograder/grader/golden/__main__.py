"""python -m autograder.grader.golden {write,check} [--course-data DIR]"""
import argparse
import sys
from pathlib import Path

from ...course_rigs import DEFAULT_COURSE_RIGS
from .cases import GOLDEN_FILE, REPO, compare, compute_all, load, save


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m autograder.grader.golden",
        description="Recompute the reference's golden outputs (write) or compare "
                    "them with the committed file (check).")
    parser.add_argument("action", choices=["write", "check"])
    parser.add_argument("--course-data", type=Path,
                        default=DEFAULT_COURSE_RIGS,
                        help="folder with the course rigs (default: ../shared/course-data)")
    parser.add_argument("--file", type=Path, default=GOLDEN_FILE, help="the golden .npz")
    args = parser.parse_args(argv)
    if not (args.course_data / "robot-arm.json").is_file():
        print(f"error: course rigs not found in {args.course_data}", file=sys.stderr)
        return 2
    outputs = compute_all(args.course_data)
    if args.action == "write":
        save(args.file, outputs)
        print(f"wrote {len(outputs)} arrays to {args.file}")
        return 0
    problems = compare(load(args.file), outputs)
    for problem in problems:
        print(problem)
    print(f"{len(outputs)} arrays checked, {len(problems)} differ")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
