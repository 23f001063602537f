"""``planners``: the planner kinds that ``--planner`` and the scenario key
``planner_kind`` accept."""

from drake_adaptive.cli._common import add_command
from drake_adaptive.planners import planner_description, planner_names


def cmd_planners(args) -> int:
    names = planner_names()
    width = max(map(len, names))
    for name in names:
        line = name if args.names_only else (
            f"{name:{width}s}  {planner_description(name)}")
        print(line)
    return 0


def register(sub) -> None:
    """Adds this module's subcommands to ``sub``."""
    p = add_command(sub, "planners", cmd_planners,
                    help="list the planner kinds")
    p.add_argument("--names-only", action="store_true",
                   help="one name a line, nothing else")
