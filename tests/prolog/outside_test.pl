% include_outside(Bool) of placekb_learn/1 (SPEC §11, issue 22 item 3): the thesis CSV
% with two to-x values written in millimetres (CSV lines 5 and 9), imported before the
% surface was stored. Left out by default, the SpoonSoup destination model stays on the
% table (every mean at x < 0, where the IslandArea lies); with include_outside(true) a
% component goes where the slipped rows are, hundreds of metres away.
:- use_module(library(plunit)).
:- use_module(library(lists)).
:- use_module(library(readutil)).
:- use_module(library(placekb)).
:- use_module(placekb_test_util).

:- shared_file_or_skip('thesis_placements.csv', _).

% Line N of the CSV with field 10 (to-x) in millimetres, when N is 5 or 9.
slipped_line(N, Line, Out) :-
    (   memberchk(N, [5, 9])
    ->  split_string(Line, ",", "", Fields),
        nth1(10, Fields, X),
        number_string(V, X),
        Mm is abs(V) * 1000,
        format(string(MmS), "~w", [Mm]),
        nth1(10, Fields, _, Rest),
        nth1(10, Slipped, MmS, Rest),
        atomic_list_concat(Slipped, ',', Out)
    ;   Out = Line
    ).

setup :-
    shared_file_or_skip('thesis_placements.csv', Csv),
    read_file_to_string(Csv, Text, []),
    split_string(Text, "\n", "", Lines0),
    ( append(Lines, [""], Lines0) -> true ; Lines = Lines0 ),
    findall(O, (nth1(N, Lines, L), slipped_line(N, L, O)), Out),
    temp_store(Db),
    atom_concat(Db, '.csv', Slip),
    setup_call_cleanup(open(Slip, write, S),
                       forall(member(L, Out), format(S, "~w~n", [L])),
                       close(S)),
    placekb_cli(['--db', Db, 'import-csv', Slip]),
    placekb_cli(['--db', Db, surface, set, 'KITCHEN', 'IslandArea', '--x', '-0.9175',
                 '--y', '1.7925', '--sx', '0.805', '--sy', '2.455']),
    delete_file(Slip),
    nb_setval(outside_test_db, Db),
    placekb_open(Db).

cleanup :-
    placekb_close,
    nb_getval(outside_test_db, Db),
    remove_store(Db).

spoon_mean_xs(Xs) :-
    findall(X, placement_component(key(_, _, _, _, 'SpoonSoup'), destination, _, _,
                                   mean(X, _), _, _), Xs).

:- begin_tests(outside, [setup(setup), cleanup(cleanup)]).

test(left_out_unless_included) :-
    placekb_learn([]),
    spoon_mean_xs(Xs),
    assertion(Xs \== []),
    forall(member(X, Xs), assertion(X < 0)),
    placekb_learn([include_outside(true)]),
    spoon_mean_xs(Ys),
    max_list(Ys, Far),
    assertion(Far > 100),
    placekb_learn([include_outside(false)]),
    spoon_mean_xs(Zs),
    msort(Xs, S1), msort(Zs, S2),
    assertion(S1 == S2).

:- end_tests(outside).
