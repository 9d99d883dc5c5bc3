% Shared by knowrob_bench.pl and knowrob_semweb.pl: times each query warm.
run_all :-
    forall(member(Q, [occurs, grasp, subclass, action, temporal]), time_query(Q)).

time_query(Q) :-
    aggregate_all(count, call(Q, _), N),            % the warm run
    runs(N, Runs),
    findall(S, ( between(1, Runs, _), timed(Q, S) ), Ss),
    msort(Ss, Sorted),
    length(Sorted, L), M is L // 2, nth0(M, Sorted, Median),
    format("query ~w answers ~d seconds ~6f~n", [Q, N, Median]).

runs(N, R) :- ( N > 20000 -> R = 3 ; N > 1000 -> R = 5 ; R = 15 ).

timed(Q, S) :-
    get_time(T0),
    aggregate_all(count, call(Q, _), _),
    get_time(T1),
    S is T1 - T0.
