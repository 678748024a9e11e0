"""``python -m kneeexu.knee <scenario.yaml>``: what a scenario's knee is built from."""

import argparse

from .. import scenario as scenario_io
from .describe import describe_knee, meniscus_markdown, summary


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m kneeexu.knee",
                                     description="Describe the knee of a scenario.")
    parser.add_argument("scenario", help="scenario YAML file")
    parser.add_argument("--notes", action="store_true", help="also print every note")
    parser.add_argument("--meniscus-markdown", action="store_true",
                        help="print the meniscus joint tables as markdown instead")
    args = parser.parse_args(argv)
    model = describe_knee(scenario_io.load(args.scenario))
    if args.meniscus_markdown:
        print(meniscus_markdown(model))
        return 0
    for line in summary(model) + (list(model.notes) if args.notes else []):
        print(line)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
