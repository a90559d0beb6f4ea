"""The LIGGGHTS lines that book a case's energy budget (fixes/fix_energy_budget.h)."""

from dryconv.core.layouts import vector_names


def template_lines(fix_id, every, part, shear_rate_variable="${shear_rate}"):
    """The fix (it must come before the first run of the process chain, since it adds slots to
    the contact history) and its print, a row of every output per `every` steps into
    energy_budget.<part>.dat, whose first line names the columns (step, then the fix's)."""
    names = vector_names("energy/budget")
    values = " ".join(f"${{eb_{k + 1}}}" for k in range(len(names)))
    variables = "".join(
        f"variable        eb_{k + 1} equal f_{fix_id}[{k + 1}]\n" for k in range(len(names))
    )
    fix = f"fix             {fix_id} all energy/budget shear_rate {shear_rate_variable}\n"
    printer = (
        variables + f"fix             {fix_id}_print all print {every} "
        f'"${{step}} {values}" file energy_budget.{part}.dat screen no '
        f"title \"# step {' '.join(names)}\"\n"
    )
    return fix, printer
