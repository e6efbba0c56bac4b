"""Controller-side subcommands of `mrgear` (registered by analysis.cli_sim)."""


def register(sub) -> None:
    pass
