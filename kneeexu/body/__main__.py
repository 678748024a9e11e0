"""``python -m kneeexu.body <scenario.yaml>``: the body a scenario describes, segment by segment."""

import argparse

from .. import scenario as scenario_io
from ..errors import InputError
from . import describe_body, mass_report


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m kneeexu.body",
                                     description="Describe the body of a scenario.")
    parser.add_argument("scenario", help="scenario YAML file with a body: section")
    args = parser.parse_args(argv)
    sc = scenario_io.load(args.scenario)
    if sc.body is None:
        raise InputError("the scenario has no body: section", file=args.scenario, key="body")
    model = describe_body(sc.body, name=sc.name)
    for note in model.notes:
        print(note)
    print(f"{'segment':26s} {'regression kg':>13s} {'model kg':>9s} {'change':>8s}")
    for r in mass_report(model):
        print(f"{r['segment']:26s} {r['regression_kg']:13.3f} {r['model_kg']:9.3f} "
              f"{r['change_percent']:+7.1f}%")
    print(f"{len(model.segments)} bodies, {len(model.joints)} joints, "
          f"{len(model.bushings)} skin bushings; whole-body CoM height "
          f"{model.centre_of_mass()[1]:.0f} mm")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
