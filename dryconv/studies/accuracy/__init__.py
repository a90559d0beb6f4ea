"""What accuracy costs in time: the error of each numerical knob against its wall time.

    python3 -m dryconv accuracy [--jobs 2] [--no-run]      (`make accuracy`)

Runs its cases through the case runner (python3 -m dryconv case) into cases/accuracy/, at most
--jobs at once, then compares every case with the reference of its knob (the finest setting)
and writes
  postprocess/figures/accuracy.md    the tables, the wall times and the recommended preset
  postprocess/figures/accuracy.csv   one row per (I, knob, setting, output)
  postprocess/figures/accuracy.png   error against wall time, one curve per knob
A case already finished is reused by the runner itself ("already finished"), so a second run
only redraws; an interrupted run resumes from the cases' last checkpoints.

Knobs, each around the defaults (2000 grains, 50 steps per contact, heat every 10 steps, skin
0.1 d, tau = 1 and 100, kappa = 1e-3, rolling and twisting torques):
  stride   --heat-every 1 (reference), 5, 10, 25, 50: one mechanical trajectory (heat does
           not act on the motion), so the differences are the stride's systematic error alone;
           the heat averages of every stride are taken on the reference's window;
  dt       --steps-per-contact 25, 50, 100 (reference);
  N        --N 1000, 2000, 5000 (reference at I = 1e-2; at I = 0.1 10000 is the reference);
  window   the first 1, 2.5, 5 strain of the production run of the N reference, each averaged
           as the runner averages a whole run (MSER-5 window, block errors), against its full
           window: no extra run;
  skin     --skin 0.05, 0.1 (reference), 0.2: exact neighbour lists at any skin (delay 0), so
           only the roundoff of the summation order differs; a cost knob.
Every point carries its systematic error (value - reference) and the statistical error of the
difference (the point's and the reference's standard errors in quadrature). Five chaos replicas
of the default case (the three skins and seeds 2 and 3) calibrate those block-averaging errors,
and the paper's protocol (5000 grains, 10 strain) sets the bar of the recommended preset.
"""
