"""The LIGGGHTS set-up of the paper's grains, as text, for the small inputs that tests and
benchmarks write (the cases themselves use cases/templates/setup.in, which does the same)."""

from dryconv.core import params as P

SETUP = """
units           si
soft_particles  yes
atom_style      granular
atom_modify     map array
boundary        p p p
newton          off
communicate     single vel yes
read_data       {data}
neighbor        {skin} bin
neigh_modify    delay 0
pair_style      gran model hertz tangential history
pair_coeff      * *
fix             m1 all property/global youngsModulus peratomtype {youngs}
fix             m2 all property/global poissonsRatio peratomtype {poisson}
fix             m3 all property/global coefficientRestitution peratomtypepair 1 {restitution}
fix             m4 all property/global coefficientFriction peratomtypepair 1 {friction}
timestep        {dt}
fix             integrate all nve/sphere
"""


def granular_setup(data, youngs, dt, skin=P.SKIN):
    """Input text that reads `data` and sets up the grains, contacts and time integration."""
    return SETUP.format(
        data=data,
        youngs=youngs,
        dt=dt,
        skin=skin,
        poisson=P.POISSON,
        restitution=P.RESTITUTION,
        friction=P.FRICTION,
    )
