% The arrangement model's predicates (SPEC §8) on the real thesis CSV: object_footprint/2,
% placement_seat/3, placement_costmap/3 with model(arrangement) (keep-out term, ignored/1,
% placed/4, NaN), costmap_sample/2 avoiding the keep-out, samples in the seats' shares
% (with and without spread(F)), costmap_value/4 inside it,
% costmap_components/2 on both forms, placement_order/2 without episodes. Expectations are
% geometry computed here (seat frames, footprint distances), not the library's numbers.
:- use_module(library(plunit)).
:- use_module(library(lists)).
:- use_module(library(apply)).
:- use_module(library(placekb)).
:- use_module(placekb_test_util).

:- shared_file_or_skip('thesis_placements.csv', _).

setup :-
    shared_file_or_skip('thesis_placements.csv', Csv),
    temp_store(Db),
    placekb_cli(['--db', Db, 'import-csv', Csv]),
    placekb_cli(['--db', Db, surface, set, 'KITCHEN', 'IslandArea', '--x', '-0.9175',
                 '--y', '1.7925', '--sx', '0.805', '--sy', '2.455']),
    placekb_cli(['--db', Db, learn]),
    nb_setval(arrangement_test_db, Db),
    placekb_open(Db, [read_only(true)]).

cleanup :-
    placekb_close,
    nb_getval(arrangement_test_db, Db),
    forall(member(Suffix, ['', '-wal', '-shm']),
           ( atom_concat(Db, Suffix, F), ( exists_file(F) -> delete_file(F) ; true ) )).

seats(Seats) :-
    findall(I-seat(X, Y, F), placement_seat(key(_, _, _, _), I, seat(X, Y, F)), Seats).

nearest_seat(X, Y, seat(SX, SY, F)) :-
    seats(Seats),
    findall(D-seat(SX0, SY0, F0),
            ( member(_-seat(SX0, SY0, F0), Seats), D is (SX0-X)**2 + (SY0-Y)**2 ), Ds),
    min_member(_-seat(SX, SY, F), Ds).

weighted_mean(Cs, MX, MY) :-
    foldl([component(_, W, mean(X, Y), _, _), X0-Y0, X1-Y1]>>(X1 is X0 + W*X, Y1 is Y0 + W*Y),
          Cs, 0.0-0.0, MX-MY).

:- begin_tests(arrangement, [setup(setup), cleanup(cleanup)]).

test(footprints) :-
    object_footprint('BowlLarge', circle(D)), D =:= 0.16,
    object_footprint('SpoonSoup', box(L, W)), L =:= 0.18, W =:= 0.04,
    object_footprint('NoSuchThing', circle(F)), F =:= 0.10,
    aggregate_all(count, object_footprint(_, _), N), assertion(N >= 15).

test(seats_face_into_the_table) :-
    seats(Seats),
    length(Seats, N), assertion(N >= 4),
    forall(member(_-seat(X, Y, F), Seats),
           ( assertion(between_(X, -1.32, -0.515)), assertion(between_(Y, 0.565, 3.02)),
             assertion(( member(G, [0.0, 1.5707963, -1.5707963, 3.1415926]),
                         abs(F - G) < 1.0e-6 )) )).

between_(V, Lo, Hi) :- V >= Lo, V =< Hi.

test(spoon_right_of_the_bowl_that_is_there) :-
    forall(member(BX-BY, [-0.75-1.06, -0.71-1.10]),
           ( placement_costmap(spoon, [model(arrangement), grid(false),
                                       placed([placed(bowl, BX, BY)])], M),
             M = costmap(Cs, none, keepout(box(_, _), [placed('BowlLarge', BX1, BY1, _, circle(_))])),
             assertion(BX1 =:= BX), assertion(BY1 =:= BY),
             weighted_mean(Cs, MX, MY),
             nearest_seat(BX, BY, seat(_, _, F)),
             Right is (MX-BX)*sin(F) - (MY-BY)*cos(F),
             assertion(Right > 0.05), assertion(Right < 0.25) )).

test(samples_avoid_the_bowl) :-
    placement_costmap(spoon, [grid(false), placed([placed(bowl, -0.75, 1.06)])], M),
    costmap_seed(3),
    forall(between(1, 50, _),
           ( costmap_sample(M, pose(X, Y, _)),
             assertion(sqrt((X+0.75)**2 + (Y-1.06)**2) >= 0.08) )),
    costmap_value(M, -0.75, 1.06, V), assertion(V =:= 0.0).

test(ignored_far_object) :-
    placement_costmap(spoon, [grid(false), placed([placed(bowl, 100, 100)]), ignored(L)], M),
    assertion(L == [placed(bowl, 100.0, 100.0)]),   % as the caller named it
    placement_costmap(spoon, [grid(false)], M0),
    costmap_components(M, C), costmap_components(M0, C0),
    assertion(C == C0).

test(placed_with_yaw) :-
    placement_costmap(cup, [grid(false), placed([placed(bowl, -0.75, 1.06),
                                                   placed(spoon, -0.76, 1.21, 0.0)])], M),
    M = costmap([_|_], none, keepout(_, [_, placed('SpoonSoup', _, _, Yaw, box(_, _))])),
    assertion(Yaw =:= 0.0).

% weights(uniform) applies under the arrangement model too (SPEC §11, issue 22 item 6):
% 1/N each, the same components (means, covariances) as the learned weights give, with
% and without a placed bowl; the learned weights differ, so uniform changed something.
test(weights_uniform_under_the_arrangement) :-
    % Two bowls at two seats start two settings: two components of different learned weights.
    forall(member(Placed, [[], [placed(bowl, -0.75, 1.06), placed(bowl, -1.1, 1.06)]]),
           ( placement_costmap(spoon, [grid(false), placed(Placed)], costmap(L, none, K)),
             placement_costmap(spoon, [grid(false), placed(Placed), weights(uniform)],
                               costmap(U, none, K1)),
             assertion(K1 == K),
             length(U, N), length(L, NL),
             assertion(N == NL), assertion(N > 1),
             forall(member(component(_, W, _, _, _), U), assertion(abs(W - 1/N) < 1e-12)),
             maplist([component(I, _, Me, C, Y), component(I, _, Me, C, Y)]>>true, U, L),
             findall(W, member(component(_, W, _, _, _), L), LW),
             sort(LW, Distinct), length(Distinct, ND),
             assertion(ND > 1) )).

% The issue's typo: place([...]) for placed([...]) is an error now, not the costmap of an
% empty table.
test(typo_of_placed, [error(domain_error(placekb_option, place(_)),
                            context(placekb:placement_costmap/3, _))]) :-
    placement_costmap(spoon, [place([placed(bowl, -0.75, 1.06)])], _).

test(nan_is_a_type_error, [error(type_error(_, _))]) :-
    X is nan,
    placement_costmap(spoon, [placed([placed(bowl, X, 1.0)])], _).

test(no_seat_left) :-
    seats(Seats),
    findall(placed(bowl, X, Y), member(_-seat(X, Y, _), Seats), Bowls),
    placement_costmap(bowl, [grid(false), placed(Bowls)], M),
    assertion(M = costmap([], none, _)).

test(thesis_pinned_keeps_its_form) :-
    placement_costmap(spoon, [model(thesis), grid(false)], M),
    assertion(M = costmap([_|_], none)),
    costmap_components(M, [_|_]).

test(grid_masked) :-
    placement_costmap(spoon, [placed([placed(bowl, -0.75, 1.06)])],
                      costmap(_, grid(OX, OY, R, Cols, _, Rows), _)),
    % the cell holding the bowl's centre, if the grid covers it, is 0
    C is floor((-0.75 - OX) / R), Rw is floor((1.06 - OY) / R),
    (   C >= 0, C < Cols, nth0(Rw, Rows, Row)
    ->  nth0(C, Row, V), assertion(V =:= 0.0)
    ;   true
    ).

test(order_needs_episodes, [error(existence_error(placekb_episodes, _))]) :-
    placement_order([], _).

% With nothing placed, 20,000 samples land at each seat in the share the costmap's
% weights give it (SPEC §5), with and without spread(0.4). A pose and a component belong
% to their nearest seat (the seats are 30 cm and more apart, the spoon's deviations a few
% cm). Pearson's statistic against the 0.999 quantile of chi-square with df = cells - 1
% (printed table; cells expected to hold fewer than 5 samples pooled with the smallest).
test(samples_follow_the_seat_weights) :-
    placement_costmap(spoon, [grid(false)], M),
    costmap_components(M, Cs),
    seats(Seats), length(Seats, NS), NS1 is NS - 1, numlist(0, NS1, Is),
    maplist([I, W]>>( aggregate_all(sum(W0),
                                    ( member(component(_, W0, mean(X, Y), _, _), Cs),
                                      nearest_seat_index(Seats, X, Y, I) ), W) ), Is, Ws),
    forall(member(Opts, [[], [spread(0.4)]]),
           ( costmap_seed(9),
             costmap_samples(M, 20000, Opts, Ps),
             maplist([pose(X, Y, _), I]>>nearest_seat_index(Seats, X, Y, I), Ps, PIs),
             msort(PIs, Sorted), clumped(Sorted, Counts),
             maplist([I, N]>>( memberchk(I-N, Counts) -> true ; N = 0 ), Is, Ns),
             chi2_cells(Ns, Ws, Stat, Df),
             nth1(Df, [10.828, 13.816, 16.266, 18.467, 20.515, 22.458, 24.322, 26.124], Crit),
             assertion(Stat < Crit) )).

nearest_seat_index(Seats, X, Y, I) :-
    findall(D-I0, ( member(I0-seat(SX, SY, _), Seats), D is (SX-X)**2 + (SY-Y)**2 ), Ds),
    min_member(_-I, Ds).

chi2_cells(Ns, Ws, Stat, Df) :-
    sum_list(Ns, N), sum_list(Ws, WT),
    maplist([O, W, E-O]>>(E is N * W / WT), Ns, Ws, Cells0),
    partition([E-_]>>(E >= 5), Cells0, Big, Small),
    foldl([E-O, E0-O0, E1-O1]>>(E1 is E0 + E, O1 is O0 + O), Small, 0-0, PE-PO),
    (   Small == [] -> Cells = Big
    ;   msort(Big, [SE-SO|Rest]), E2 is SE + PE, O2 is SO + PO, Cells = [E2-O2|Rest]
    ),
    foldl([E-O, S0, S]>>(S is S0 + (O - E)**2 / E), Cells, 0, Stat),
    length(Cells, K), Df is K - 1.

test(spread_samples_avoid_the_bowl) :-
    placement_costmap(spoon, [grid(false), placed([placed(bowl, -0.75, 1.06)])], M),
    costmap_seed(3),
    costmap_samples(M, 200, [spread(0.4)], Ps),
    length(Ps, 200),
    forall(member(pose(X, Y, _), Ps),
           assertion(sqrt((X+0.75)**2 + (Y-1.06)**2) >= 0.08)).

:- end_tests(arrangement).
