# The two commands of the README. Both install what is missing first (tools/setup.sh).
.PHONY: run test test-long test-loaded setup bench reproduce results check-fresh sweep
run:          ## the main job: the simulated Panda (RViz if a display is available)
	bash tools/run.sh
test:         ## the whole default test suite
	bash tools/test.sh
test-long:    ## also the long suites
	PANDA_SIM_LONG=1 bash tools/test.sh
test-loaded:  ## the default suite N times in a row (3) beside a busy core: out/test_loaded/summary.txt
	bash tools/test_under_load.sh
setup:        ## install and build only
	bash tools/setup.sh
bench:        ## the performance benchmark (prints figures)
	bash tools/setup.sh && bash -c 'source tools/env.sh && python3 tools/benchmark.py $(BENCH_ARGS)'
reproduce:    ## every thesis experiment, headless, into OUT (default out/reproduce): plots, CSV, RESULTS.md
	bash tools/setup.sh && bash -c 'source tools/env.sh && rosrun panda_sim reproduce --out $(or $(OUT),out/reproduce) $(REPRODUCE_ARGS)'
results:      ## the committed results: the full reproduce at the checked-out commit, then docs/RESULTS.md, docs/results/ and every generated doc block from its JSON
	bash tools/setup.sh && bash -c 'source tools/env.sh && rosrun panda_sim reproduce --out out/reproduce && python3 tools/render_results.py --from out/reproduce'
check-fresh:  ## fails while a committed run (results, benchmark, sweep) is stale: names the files changed since its digest
	bash -c 'source tools/env.sh && python3 tools/check_fresh.py'
sweep:        ## the robustness sweep (SPEC, default sweeps/default.yaml) into OUT (out/sweep), then docs/robustness.md
	bash tools/setup.sh && bash -c 'source tools/env.sh && rosrun panda_sim sweep run $(or $(SPEC),sweeps/default.yaml) --out $(or $(OUT),out/sweep) $(SWEEP_ARGS) && rosrun panda_sim sweep report $(or $(OUT),out/sweep) --doc docs/robustness.md'
