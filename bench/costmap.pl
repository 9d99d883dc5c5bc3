% Latency of placement_costmap/3 from swipl, model(thesis) and model(arrangement) side by
% side (SPEC §6, issue 5 targets: components only
% <= 20 us, with a 1 cm grid over the thesis table <= 2 ms). Run by bench/costmap.sh:
%   swipl -p library=prolog -p foreign=BUILD/lib bench/costmap.pl STORE
% STORE holds the learned thesis models and the IslandArea surface.
:- use_module(library(placekb)).
:- use_module(library(lists)).
:- use_module(library(pairs)).

:- initialization(main, main).

main :-
    current_prolog_flag(argv, [Db|_]),
    placekb_open(Db, [read_only(true)]),
    % Both models in one run, side by side (issue 12: arrangement within 3x of thesis).
    forall(member(Model, [thesis, arrangement]), bench_model(Model)),
    placekb_close.

bench_model(Model) :-
    format("model(~w):~n", [Model]),
    Bowl = [placed([placed(bowl, -0.75, 1.06)]), model(Model)],
    latency('components only, spoon given a bowl', 20000,
            placement_costmap(spoon, [grid(false)|Bowl], _)),
    latency('components only, nothing placed', 20000,
            placement_costmap(spoon, [grid(false), model(Model)], _)),
    latency('1 cm grid, spoon given a bowl', 2000,
            placement_costmap(spoon, Bowl, _)),
    latency('1 cm grid, every spoon component (table-clipped)', 500,
            placement_costmap(spoon, [model(Model)], _)),
    placement_costmap(spoon, [model(Model)], M),
    arg(2, M, grid(_, _, _, Cols, Rows, _)),
    format("  (that grid: ~w x ~w cells)~n", [Cols, Rows]),
    latency('costmap_value/4 on that costmap', 20000, costmap_value(M, -0.7, 1.2, _)),
    latency('costmap_sample/2', 20000, costmap_sample(M, _)),
    placement_costmap(spoon, [grid(false)|Bowl], MB),
    latency('costmap_sample/2 given a bowl (keep-out)', 20000,
            costmap_sample(MB, _)).

%   latency(+Label, +N, :Goal): N timed calls of Goal after N/10 warm-up calls; prints
%   p50, p99 and the mean in microseconds of wall time (get_time/1) and, because a
%   loaded machine pre-empts the process, also of this thread's CPU time
%   (statistics(cputime)). The timers' own cost (the median of N empty timings) is
%   subtracted.
latency(Label, N, Goal) :-
    W is max(1, N // 10),
    forall(between(1, W, _), once(Goal)),
    findall(D-C, ( between(1, N, _), timed(true, D, C) ), Empty),
    pairs_keys_values(Empty, EW, EC),
    percentile(EW, 0.5, OW), percentile(EC, 0.5, OC),
    findall(D-C, ( between(1, N, _), timed(Goal, D0, C0),
                   D is max(0.0, D0 - OW), C is max(0.0, C0 - OC) ), Ds),
    pairs_keys_values(Ds, Wall, Cpu),
    percentile(Wall, 0.5, P50), percentile(Wall, 0.99, P99),
    percentile(Cpu, 0.5, C50), percentile(Cpu, 0.99, C99),
    sum_list(Wall, Sum), Mean is Sum / N,
    format("~w~t~52|wall p50 ~1f p99 ~1f mean ~1f us | cpu p50 ~1f p99 ~1f us (n=~D)~n",
           [Label, P50*1e6, P99*1e6, Mean*1e6, C50*1e6, C99*1e6, N]).

timed(Goal, Wall, Cpu) :-
    statistics(cputime, C0), get_time(T0),
    once(Goal),
    get_time(T1), statistics(cputime, C1),
    Wall is T1 - T0, Cpu is C1 - C0.

percentile(Xs, P, V) :-
    msort(Xs, S),
    length(S, N),
    I is min(N - 1, floor(P * N)),
    nth0(I, S, V).
