# dryconv front door. `make` lists the targets; `make case` and `make test` set up everything
# they need (Debian packages, configure, build) on a fresh machine.

PYTHON := /usr/bin/python3
BUILD  := build
JOBS   := $(shell nproc 2>/dev/null || echo 2)

# Case parameters (see README.md): inertial number, thermal number(s), preset (quick: N=2000,
# STRAIN=5; paper: N=5000, STRAIN=10, cases/params.py), grains and measured shear strain (empty:
# the preset's), MPI ranks, stiffness number sigma_yy/E, seed of the initial packing, servo mass
# per area in m/d^2, contact torques (none, rolling, rolling_twisting), strain between VTK dumps.
I          ?= 1e-2
tau        ?=
PRESET     ?= quick
N          ?=
STRAIN     ?=
NP         ?= 1
KAPPA      ?= 1e-3
SEED       ?= 1
M          ?= 0.1
TORQUES    ?= rolling_twisting
VTK_STRAIN ?= 1
ENERGY_BUDGET ?= no
HEAT_METHOD ?= chebyshev

.DEFAULT_GOAL := help
.PHONY: help deps configure build case test bench rheology rheology-runs figures clean \
        campaign campaign-runs campaign-slurm accuracy soak

## help: list the targets
help:
	@grep -E '^## ' $(MAKEFILE_LIST) | sed 's/^## /  make /'

## deps: install the missing Debian packages (needs root; silent when all are there)
deps:
	@bash tools/install_deps.sh

$(BUILD)/CMakeCache.txt: CMakeLists.txt tests/CMakeLists.txt | deps
	@mkdir -p $(BUILD)
	@cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release -DBUILD_TESTING=ON > $(BUILD)/configure.log 2>&1 \
	  || { cat $(BUILD)/configure.log; exit 1; }

configure: deps $(BUILD)/CMakeCache.txt

## build: configure and build the driver, our fixes and the C++ tests
build: configure
	@cmake --build $(BUILD) -j $(JOBS) -- --no-print-directory

## case: run one case, e.g. make case I=1e-2 tau=100 [PRESET=quick|paper N= STRAIN= NP= KAPPA= SEED= M= TORQUES= VTK_STRAIN= ENERGY_BUDGET= HEAT_METHOD=]
case: build
	@$(PYTHON) cases/run_case.py --I='$(I)' --tau='$(tau)' --preset='$(PRESET)' --N='$(N)' --strain='$(STRAIN)' \
	  --np='$(NP)' --kappa='$(KAPPA)' --seed='$(SEED)' --servo-mass='$(M)' \
	  --torques='$(TORQUES)' --vtk-strain='$(VTK_STRAIN)' --energy-budget='$(ENERGY_BUDGET)' \
	  --heat-method='$(HEAT_METHOD)'

## test: run the whole test suite (CTest: C++ unit tests, driver and Python tests)
test: build
	@cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

## bench: measure speed (steps/s) and write BENCHMARKS.md
bench: build
	@$(PYTHON) tools/bench.py

# The rheology of issue 3: 5000 grains at kappa = 1e-3 for four I, torques off and on, and
# one I at kappa = 1e-4; each point is a case folder, run in parallel by make's own job server.
RHEOLOGY_I      := 3e-3 1e-2 3e-2 1e-1
RHEOLOGY_STRAIN_3e-3 := 6
RHEOLOGY_STRAIN_1e-2 := 10
RHEOLOGY_STRAIN_3e-2 := 15
RHEOLOGY_STRAIN_1e-1 := 20
RHEOLOGY_RUNS   := $(foreach i,$(RHEOLOGY_I),$(foreach t,none rolling_twisting,rheology/$(i)/$(t)/1e-3)) \
                   rheology/1e-2/rolling_twisting/1e-4
.PHONY: $(RHEOLOGY_RUNS)

## rheology: mu(I), nu(I), z(I) with and without torques (5000 grains; ~30 min on 2 cores)
rheology: build
	@$(MAKE) --no-print-directory -j $(JOBS) rheology-runs
	@$(PYTHON) postprocess/fig_rheology.py

rheology-runs: $(RHEOLOGY_RUNS)

$(RHEOLOGY_RUNS): rheology/%:
	@$(PYTHON) cases/run_case.py --I=$(word 1,$(subst /, ,$*)) --torques=$(word 2,$(subst /, ,$*)) \
	  --kappa=$(word 3,$(subst /, ,$*)) --N=5000 --strain=$(RHEOLOGY_STRAIN_$(word 1,$(subst /, ,$*)))

# The paper's campaign (tools/campaign.py): one case per I with all its tau, run in parallel
# by make's own job server; finished cases are kept and interrupted ones resume, so running it
# again redoes nothing. CAMPAIGN_I / CAMPAIGN_TAU / CAMPAIGN_NP change the grid and the ranks;
# CAMPAIGN_SEEDS="1 2 3" runs every I once per packing seed (honest error bars in Fig. 2).
# HEAT_METHOD=euler runs the stiff heat fields as the campaigns before 2026-12-12 did.
CAMPAIGN_I     ?= 3e-3 1e-2 3e-2 1e-1
CAMPAIGN_SEEDS ?= 1
CAMPAIGN_TAU   ?= 1e-2 3e-2 1e-1 3e-1 1e0 3e0 1e1 3e1 1e2 3e2 1e3 3e3 1e4 3e4 1e5
CAMPAIGN_NP    ?= 1
CAMPAIGN_PRESET ?= paper
CASES_DIR      ?= cases
CAMPAIGN_ARGS   = --I='$(CAMPAIGN_I)' --tau='$(CAMPAIGN_TAU)' --seeds='$(CAMPAIGN_SEEDS)' \
                  --preset='$(CAMPAIGN_PRESET)' \
                  --N='$(N)' --strain='$(STRAIN)' --np='$(CAMPAIGN_NP)' --cases-dir='$(abspath $(CASES_DIR))' \
                  --heat-method='$(HEAT_METHOD)'
CAMPAIGN_RUNS  := $(addprefix campaign/,$(shell seq 0 $$(( $(words $(CAMPAIGN_I)) * $(words $(CAMPAIGN_SEEDS)) - 1 ))))
.PHONY: $(CAMPAIGN_RUNS)

## campaign: the paper's grid, 4 I x 15 tau, 5000 grains (PRESET paper); then the figures
campaign: build
	@echo "start $$(date -u +%FT%TZ) $$(date +%s) make campaign" >> '$(CASES_DIR)/campaign-wall.log'
	@$(MAKE) --no-print-directory -j $(JOBS) campaign-runs; status=$$?; \
	  echo "end $$(date -u +%FT%TZ) $$(date +%s) exit $$status" >> '$(CASES_DIR)/campaign-wall.log'; \
	  exit $$status
	@$(MAKE) --no-print-directory figures CASES_DIR='$(CASES_DIR)'

campaign-runs: $(CAMPAIGN_RUNS)

$(CAMPAIGN_RUNS): campaign/%:
	@$(PYTHON) tools/campaign.py run $* $(CAMPAIGN_ARGS)

## campaign-slurm: write campaign.sbatch, the same campaign as a Slurm job array (sbatch it)
campaign-slurm:
	@$(PYTHON) tools/campaign.py slurm $(CAMPAIGN_ARGS) --hours='$(or $(HOURS),24)' \
	  --partition='$(SLURM_PARTITION)'

## accuracy: what accuracy costs in time (tools/accuracy.py; table and plot in postprocess/figures)
accuracy: build
	@$(PYTHON) tools/accuracy.py

## soak: the hard cases run long and checked (tools/soak.py; table in postprocess/figures/soak.md)
soak: build
	@$(PYTHON) tools/soak.py

## figures: rebuild postprocess/figures/ from the cases that exist (only what is stale)
# (each script says so and goes on when it finds nothing to draw, e.g. no heat case yet)
FIGURE_SCRIPTS = "fig_rheology.py '$(CASES_DIR)'" "fig2_fluxes.py '$(CASES_DIR)' postprocess/figures" \
                 "fig3_transients.py --cases-dir '$(CASES_DIR)'" \
                 "summary_table.py --cases-dir '$(CASES_DIR)'" "case_page.py --cases-dir '$(CASES_DIR)'" \
                 "fig_vtk_views.py"
figures:
	@failed=0; for s in $(FIGURE_SCRIPTS); do \
	  eval $(PYTHON) postprocess/$$s || failed=$$((failed + 1)); done; \
	  [ $$failed -eq 0 ] || echo "figures: $$failed script(s) had nothing to draw or failed (see above)"

## clean: remove the build tree (case folders under cases/ are kept)
clean:
	rm -rf $(BUILD)
