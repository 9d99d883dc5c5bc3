% Latency of placement_costmap/3 from swipl (SPEC §6, issue 5 targets: components only
% <= 20 us, with a 1 cm grid over the thesis table <= 2 ms). Run by bench/costmap.sh:
%   swipl -p library=prolog -p foreign=BUILD/lib bench/costmap.pl STORE
% STORE holds the learned thesis models and the IslandArea surface.
:- use_module(library(placekb)).
:- use_module(library(lists)).

:- initialization(main, main).

main :-
    current_prolog_flag(argv, [Db|_]),
    placekb_open(Db, [read_only(true)]),
    Bowl = [placed([placed(bowl, -0.75, 1.06)])],
    latency('components only, spoon given a bowl', 20000,
            placement_costmap(spoon, [grid(false)|Bowl], _)),
    latency('components only, nothing placed', 20000,
            placement_costmap(spoon, [grid(false)], _)),
    latency('1 cm grid, spoon given a bowl', 2000,
            placement_costmap(spoon, Bowl, _)),
    latency('1 cm grid, every spoon component (table-clipped)', 500,
            placement_costmap(spoon, [], _)),
    placement_costmap(spoon, [], M),
    M = costmap(_, grid(_, _, _, Cols, Rows, _)),
    format("  (that grid: ~w x ~w cells)~n", [Cols, Rows]),
    latency('costmap_value/4 on that costmap', 20000, costmap_value(M, -0.7, 1.2, _)),
    latency('costmap_sample/2', 20000, costmap_sample(M, _)),
    placekb_close.

%   latency(+Label, +N, :Goal): N timed calls of Goal after N/10 warm-up calls; prints
%   p50, p99 and the mean in microseconds. Each call is timed alone with get_time/1; the
%   timer's own cost (the median of N empty timings) is subtracted.
latency(Label, N, Goal) :-
    W is max(1, N // 10),
    forall(between(1, W, _), once(Goal)),
    findall(D, ( between(1, N, _), get_time(T0), get_time(T1), D is T1 - T0 ), Empty),
    percentile(Empty, 0.5, Overhead),
    findall(D, ( between(1, N, _), get_time(T0), once(Goal), get_time(T1),
                 D is max(0.0, T1 - T0 - Overhead) ), Ds),
    percentile(Ds, 0.5, P50),
    percentile(Ds, 0.99, P99),
    sum_list(Ds, Sum), Mean is Sum / N,
    format("~w~t~55|p50 ~2f us  p99 ~2f us  mean ~2f us  (n=~D)~n",
           [Label, P50*1e6, P99*1e6, Mean*1e6, N]).

percentile(Xs, P, V) :-
    msort(Xs, S),
    length(S, N),
    I is min(N - 1, floor(P * N)),
    nth0(I, S, V).
