% Enumeration and actor_pose figures of library(placekb) from swipl; run by bench/prolog.sh.
%   swipl -p library=prolog -p foreign=BUILD/lib bench/prolog_bench.pl STORE
% STORE is built by `BUILD/bench/query_bench --make-store STORE`.
:- use_module(library(placekb)).

:- initialization(main, main).

main :-
    current_prolog_flag(argv, [Db|_]),
    placekb_open(Db, [read_only(true)]),
    rate('obj_type(I, T)', obj_type(_, _), 3),
    rate('u_occurs(E, Ev, S, T)', u_occurs(_, _, _, _), 3),
    rate('u_occurs(bench_3, Ev, S, T)', u_occurs(bench_3, _, _, _), 20),
    rate('obj_type(I, knowrob:\'Bowl\')', obj_type(_, knowrob:'Bowl'), 10),
    pose_time(200000),
    placekb_close.

%   rate(+Label, :Goal, +Rounds): enumerates every solution of Goal Rounds times.
%   Wall-clock and CPU (process) rates: on a loaded machine the CPU figure is the
%   one that says what a call costs.
rate(Label, Goal, Rounds) :-
    aggregate_all(count, Goal, _),                  % warm the page cache
    get_time(T0), statistics(cputime, C0),
    forall(between(1, Rounds, _), aggregate_all(count, Goal, _)),
    get_time(T1), statistics(cputime, C1),
    aggregate_all(count, Goal, N),
    Total is N * Rounds,
    Rate is Total / (T1 - T0),
    CpuRate is Total / max(1.0e-9, C1 - C0),
    format("~w~t~45|~D solutions  ~2f M solutions/s wall, ~2f M/s CPU~n",
           [Label, Total, Rate / 1.0e6, CpuRate / 1.0e6]).

%   pose_time(+N): N actor_pose/4 calls at spread times on the 1M-sample episode,
%   minus the cost of the same loop without the call.
pose_time(N) :-
    get_time(T0), statistics(cputime, C0),
    forall(between(1, N, I), ( T is ((I * 7919) mod 1000000) * 0.01 + 0.005,
                               actor_pose(bench_poses, 'Obj_0', T, _) )),
    get_time(T1), statistics(cputime, C1),
    forall(between(1, N, I), ( T is ((I * 7919) mod 1000000) * 0.01 + 0.005,
                               ignore(T = x) )),
    get_time(T2), statistics(cputime, C2),
    Per is (T1 - T0) / N * 1.0e6,
    Loop is (T2 - T1) / N * 1.0e6,
    CPer is (C1 - C0) / N * 1.0e6,
    CLoop is (C2 - C1) / N * 1.0e6,
    format("actor_pose/4 on 1M samples~t~45|~D calls  ~3f us/call wall (loop ~3f), ~3f us/call CPU (loop ~3f)~n",
           [N, Per, Loop, CPer, CLoop]).
