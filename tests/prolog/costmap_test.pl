% placement_costmap/3 and friends on the real thesis CSV: the store is built with the
% placekb CLI (import-csv, learn, surface set); every expectation is recomputed here in
% Prolog from the component terms (2-D normal densities, covers, nearest means).
% These are thesis answers (SPEC §5): every query pins model(thesis).
:- use_module(library(plunit)).
:- use_module(library(lists)).
:- use_module(library(apply)).
:- use_module(library(process)).
:- use_module(library(readutil)).
:- use_module(library(placekb)).
:- use_module(placekb_test_util).

:- shared_file_or_skip('thesis_placements.csv', _).

make_store(Db, ExtraCsv) :-
    shared_file_or_skip('thesis_placements.csv', Csv),
    temp_store(Db),
    placekb_cli(['--db', Db, 'import-csv', Csv]),
    (   ExtraCsv == none -> true ; placekb_cli(['--db', Db, 'import-csv', ExtraCsv]) ),
    placekb_cli(['--db', Db, learn]),
    placekb_cli(['--db', Db, surface, set, 'KITCHEN', 'IslandArea', '--x', '-0.9175',
                 '--y', '1.7925', '--sx', '0.805', '--sy', '2.455']).

setup :-
    make_store(Db, none),
    nb_setval(costmap_test_db, Db),
    placekb_open(Db, [read_only(true)]).

cleanup :-
    placekb_close,
    nb_getval(costmap_test_db, Db),
    remove_db(Db).

remove_db(Db) :-
    forall(member(Suffix, ['', '-wal', '-shm']),
           ( atom_concat(Db, Suffix, F), ( exists_file(F) -> delete_file(F) ; true ) )).

% ---- the independent side ------------------------------------------------------------

pdf(X, Y, component(_, _, mean(MX, MY), cov(A, B, C), _), P) :-
    Det is A*C - B*B,
    DX is X - MX, DY is Y - MY,
    Q is (C*DX*DX - 2*B*DX*DY + A*DY*DY) / Det,
    P is exp(-Q/2) / (2*pi*sqrt(Det)).

mixture(Comps, X, Y, D) :-
    foldl([Co, S0, S]>>( Co = component(_, W, _, _, _), pdf(X, Y, Co, P), S is S0 + W*P ),
          Comps, 0.0, D).

% The component of Comps with the highest posterior w * N at (X, Y).
cover(Comps, X, Y, I) :-
    findall(V-I0, ( member(Co, Comps), Co = component(I0, W, _, _, _),
                    pdf(X, Y, Co, P), V is W*P ), Vs),
    max_member(_-I, Vs).

nearest_mean(Comps, X, Y, I) :-
    findall(D-I0, ( member(component(I0, _, mean(MX, MY), _, _), Comps),
                    D is (MX-X)**2 + (MY-Y)**2 ), Ds),
    min_member(_-I, Ds).

model(Type, Comps) :-
    placement_costmap(Type, [model(thesis), grid(false)], costmap(Comps, none)).

indices(costmap(Comps, _), Is) :-
    findall(I, member(component(I, _, _, _, _), Comps), Is).

mean_of(Comps, I, X, Y) :-
    memberchk(component(I, _, mean(X, Y), _, _), Comps).

:- begin_tests(costmap, [setup(setup), cleanup(cleanup)]).

test(term_shape) :-
    placement_costmap('SpoonSoup', [model(thesis)], costmap(Comps, grid(OX, OY, R, Cols, Rows, RowLists))),
    Comps = [component(0, W, mean(X, Y), cov(XX, XY, YY), yaw(Mu, Kappa))|_],
    maplist(float, [W, X, Y, XX, XY, YY, Mu, Kappa, OX, OY]),
    assertion(R =:= 0.01),
    length(RowLists, Rows),
    forall(member(Row, RowLists), length(Row, Cols)),
    foldl([Co, S0, S]>>( Co = component(_, Wi, _, _, _), S is S0 + Wi ), Comps, 0.0, Sum),
    assertion(abs(Sum - 1) < 1e-9).

% SPEC §6's example: spoon given a bowl at (-0.75, 1.06) is the SpoonSoup component
% nearest to the mean of the BowlLarge component the bowl covers.
test(alias_bowl_spoon) :-
    model('BowlLarge', Bowls),
    model('SpoonSoup', Spoons),
    cover(Bowls, -0.75, 1.06, B),
    mean_of(Bowls, B, BX, BY),
    nearest_mean(Spoons, BX, BY, Want),
    placement_costmap(spoon, [model(thesis), placed([placed(bowl, -0.75, 1.06)])], M),
    indices(M, Is),
    assertion(Is == [Want]),
    M = costmap([component(_, W, _, _, _)], grid(_, _, _, _, _, _)),
    assertion(W =:= 1.0),
    placement_costmap(spoon, [model(thesis), placed([placed(knowrob:'BowlLarge', -0.75, 1.06)])], M2),
    indices(M2, Is2),
    assertion(Is2 == [Want]).

test(one_bowl_each, [forall(member(B, [0, 1, 2, 3, 4, 5, 6, 7, 8]))]) :-
    model('BowlLarge', Bowls),
    (   mean_of(Bowls, B, BX, BY)
    ->  model('SpoonSoup', Spoons),
        cover(Bowls, BX, BY, Bc),
        mean_of(Bowls, Bc, CX, CY),
        nearest_mean(Spoons, CX, CY, Want),
        placement_costmap('SpoonSoup', [model(thesis), placed([placed('BowlLarge', BX, BY)]), grid(false)], M),
        indices(M, Is),
        assertion(Is == [Want])
    ;   true
    ).

test(cut_and_empty) :-
    model('SpoonSoup', Spoons),
    findall(placed('SpoonSoup', X, Y), member(component(_, _, mean(X, Y), _, _), Spoons), All),
    placement_costmap(spoon, [model(thesis), placed(All)], Empty),
    assertion(Empty == costmap([], none)),
    All = [P0|_], P0 = placed(_, X0, Y0),
    cover(Spoons, X0, Y0, C0),
    placement_costmap(spoon, [model(thesis), placed([P0]), grid(false)], Cut),
    indices(Cut, Is),
    findall(I, ( member(component(I, _, _, _, _), Spoons), I =\= C0 ), Want),
    assertion(Is == Want).

test(permutations) :-
    model('BowlLarge', [component(_, _, mean(AX, AY), _, _), component(_, _, mean(BX, BY), _, _)|_]),
    Placed = [placed('BowlLarge', AX, AY), placed('BowlLarge', BX, BY),
              placed('Cup', -0.75, 1.5), placed('SpoonSoup', -0.68, 1.2)],
    placement_costmap(spoon, [model(thesis), placed(Placed)], First),
    forall(permutation(Placed, P),
           ( placement_costmap(spoon, [model(thesis), placed(P)], M), assertion(M == First) )).

% A yaw on a placed object is a documented no-op under the thesis model (its relations
% use positions only, SPEC §5): placed/4 answers exactly what placed/3 does, grid included.
test(placed_yaw_is_a_no_op_under_thesis) :-
    forall(member(Yaw, [0.0, 1.3, -2.5]),
           ( placement_costmap(spoon, [model(thesis), placed([placed(bowl, -0.75, 1.06)])], M3),
             placement_costmap(spoon, [model(thesis), placed([placed(bowl, -0.75, 1.06, Yaw)])],
                               M4),
             assertion(M3 = costmap([_|_], grid(_, _, _, _, _, _))),
             assertion(M4 == M3) )).

test(weights_uniform) :-
    placement_costmap(spoon, [model(thesis), weights(uniform), grid(false)], costmap(Comps, none)),
    length(Comps, N),
    forall(member(component(_, W, _, _, _), Comps), assertion(abs(W - 1/N) < 1e-12)).

% Row 0 is the lowest y, the maximum is 1, every cell is the density ratio at its centre.
test(grid_cells) :-
    placement_costmap(spoon, [model(thesis), resolution(0.02)],
                      costmap(Comps, grid(OX, OY, R, Cols, Rows, RowLists))),
    assertion(R =:= 0.02),
    findall(D-(I-J),
            ( between(0, Rows, I), I < Rows, between(0, Cols, J), J < Cols,
              X is OX + (J + 0.5)*R, Y is OY + (I + 0.5)*R, mixture(Comps, X, Y, D) ),
            Ds),
    max_member(Peak-_, Ds),
    append(RowLists, Flat),
    max_list(Flat, Max),
    assertion(Max =:= 1.0),
    forall(member(D-(I-J), Ds),
           ( nth0(I, RowLists, Row), nth0(J, Row, V), assertion(abs(V - D/Peak) < 1e-9) )),
    % Clipped to the table: x in [-1.32, -0.515], y in [0.565, 3.02].
    assertion(OX >= -1.32 - 1e-9), assertion(OY >= 0.565 - 1e-9),
    assertion(OX + Cols*R =< -0.515 + R + 1e-9), assertion(OY + Rows*R =< 3.02 + R + 1e-9).

test(costmap_value) :-
    placement_costmap(spoon, [model(thesis), resolution(0.02)], M),
    M = costmap(Comps, grid(OX, OY, R, _, _, [Row0|_])),
    % At the centre of cell (0, 3) the value is that cell's.
    X is OX + 3.5*R, Y is OY + 0.5*R,
    nth0(3, Row0, Cell),
    costmap_value(M, X, Y, V),
    assertion(abs(V - Cell) < 1e-9),
    % Without a grid: scaled by the mixture's mode, so a mean of a lone component is 1.
    Comps = [C|_],
    C = component(_, _, mean(MX, MY), _, _),
    costmap_value(costmap([C], none), MX, MY, V1),
    assertion(abs(V1 - 1) < 1e-9),
    costmap_value(M, 10.0, 10.0, V0),
    assertion(V0 =:= 0.0).

test(sampling) :-
    placement_costmap(spoon, [model(thesis), placed([placed(bowl, -0.75, 1.06)]), grid(false)], M),
    costmap_seed(7), costmap_samples(M, 5, A),
    costmap_seed(7), costmap_samples(M, 5, B),
    assertion(A == B),
    length(A, 5),
    A = [pose(X, Y, Yaw)|_],
    maplist(float, [X, Y, Yaw]),
    costmap_sample(M, pose(_, _, _)),
    \+ costmap_sample(costmap([], none), _),
    costmap_samples(costmap([], none), 3, E),
    assertion(E == []).

test(symbolic_location) :-
    symbolic_location(spoon, [], L),
    assertion(L == 'IslandArea'),
    symbolic_location('SpoonSoup', [role(storage)], S),
    atom(S),
    placement_costmap(spoon, [model(thesis), role(storage), grid(false)], costmap(SC, none)),
    assertion(length(SC, 1)).

test(unknown_type, [error(existence_error(placekb_type, teapot), _)]) :-
    placement_costmap(teapot, [model(thesis)], _).

test(unknown_type_location, [error(existence_error(placekb_type, teapot), _)]) :-
    symbolic_location(teapot, [], _).

test(malformed_placed, [error(type_error(placed, foo), _)]) :-
    placement_costmap(spoon, [model(thesis), placed([foo])], _).

test(malformed_placed_number, [error(type_error(number, a), _)]) :-
    placement_costmap(spoon, [model(thesis), placed([placed(bowl, a, 1.0)])], _).

test(placed_not_a_list, [error(type_error(list, nope), _)]) :-
    placement_costmap(spoon, [model(thesis), placed(nope)], _).

test(bad_role, [error(domain_error(placekb_role, foo), _)]) :-
    placement_costmap(spoon, [model(thesis), role(foo)], _).

test(bad_resolution, [error(domain_error(positive_number, 0), _)]) :-
    placement_costmap(spoon, [model(thesis), resolution(0)], _).

test(bad_weights, [error(domain_error(placekb_weights, heavy), _)]) :-
    placement_costmap(spoon, [model(thesis), weights(heavy)], _).

% Booleans are true or false, as must_be(boolean, B) has them (on/off were accepted).
test(grid_on_is_no_boolean, [error(type_error(boolean, on), _)]) :-
    placement_costmap(spoon, [model(thesis), grid(on)], _).

% The first occurrence of an option wins, as in library(option), and later ones are not
% read (the last one won, and every one was checked).
test(first_option_wins) :-
    placement_costmap(spoon, [model(thesis), role(storage), grid(false)], Storage),
    placement_costmap(spoon, [model(thesis), role(storage), role(destination), grid(false)], M),
    assertion(M == Storage),
    placement_costmap(spoon, [model(thesis), grid(false), resolution(0.5), resolution(0)], _).

% resolved(T) names the VR type an alias resolved to (issue 15 item 13), under both
% models; the costmap terms keep their shapes. On the thesis data spoon is SpoonSoup (53
% placements against 18).
test(resolved_type) :-
    placement_costmap(spoon, [model(thesis), resolved(T), grid(false)], C),
    assertion(T == 'SpoonSoup'),
    assertion(C = costmap(_, none)),
    placement_costmap(spoon, [model(arrangement), resolved(TA), grid(false)], CA),
    assertion(TA == 'SpoonSoup'),
    assertion(CA = costmap(_, none, keepout(_, _))),
    placement_costmap('BowlLarge', [grid(false), resolved(B)], _),
    assertion(B == 'BowlLarge'),
    symbolic_location(cup, [resolved(U)], L),
    assertion(memberchk(U, ['Cup', 'GlassRound', 'GlassTall'])),
    symbolic_location(U, [], L2),
    assertion(L == L2),
    symbolic_location(spoon, [role(storage), resolved(S)], _),
    assertion(S == 'SpoonSoup'),
    \+ placement_costmap(spoon, [resolved('SpoonDessert'), grid(false)], _).

% Seeds are integers in 0..2^64-1: a bigint is out of range, not "no integer", and a
% negative seed is refused rather than wrapped (issue 15 item 11).
test(seed_bigint, [error(domain_error(between(0, 18446744073709551615),
                                      99999999999999999999999), _)]) :-
    costmap_seed(99999999999999999999999).
test(seed_negative, [error(domain_error(between(0, _), -1), _)]) :-
    costmap_seed(-1).
test(seed_largest) :-
    costmap_seed(18446744073709551615).
test(grid_cols_range, [error(domain_error(between(0, 2147483647), 4294967297), _)]) :-
    costmap_value(costmap([component(0, 1.0, mean(0, 0), cov(1, 0, 1), yaw(0, 1))],
                          grid(0.0, 0.0, 0.01, 4294967297, 1, [[1.0]])), 0, 0, _).
test(component_index_bigint, [error(domain_error(between(0, 2147483647), _), _)]) :-
    costmap_sample(costmap([component(99999999999999999999, 1.0, mean(0, 0), cov(1, 0, 1),
                                      yaw(0, 1))], none), _).
test(samples_bigint, [error(representation_error(int64_t), _)]) :-
    costmap_samples(costmap([], none), 99999999999999999999, _).

% A component index is an integer (a float such as 0.0 was accepted).
test(component_index_float, [error(type_error(integer, 0.0), _)]) :-
    costmap_sample(costmap([component(0.0, 1.0, mean(0, 0), cov(1, 0, 1), yaw(0, 1))], none), _).

% Numbers: instantiation_error when unbound, type_error(number, X) otherwise.
test(costmap_value_unbound, [error(instantiation_error, _)]) :-
    costmap_value(costmap([component(0, 1.0, mean(0, 0), cov(1, 0, 1), yaw(0, 1))], none),
                  _, 0, _).
test(costmap_value_not_number, [error(type_error(number, a), _)]) :-
    costmap_value(costmap([component(0, 1.0, mean(0, 0), cov(1, 0, 1), yaw(0, 1))], none),
                  a, 0, _).

:- end_tests(costmap).

% A second human makes the key ambiguous: the error lists both.
:- begin_tests(costmap_keys).

test(ambiguous_key) :-
    tmp_file(alice, Base), atom_concat(Base, '.csv', Csv),
    setup_call_cleanup(open(Csv, write, Out),
                       ( format(Out, "kitchen_name,human_name,context,object-type,from-location,from-x,from-y,from-orient,to-location,to-x,to-y,to-orient,arm,table_name~n", []),
                         forall(between(1, 12, K),
                                ( X is -0.9 + K*0.01,
                                  format(Out, "KITCHEN,ALICE,TABLE-SETTING,SpoonSoup,Drawer,1.0,0.8,0.0,IslandArea,~w,1.5,0.0,RIGHT,rectangular_table~n", [X]) )) ),
                       close(Out)),
    make_store(Db, Csv),
    delete_file(Csv),
    setup_call_cleanup(
        placekb_open(Db, [read_only(true)]),
        ( catch(placement_costmap(spoon, [model(thesis)], _), error(E, _), true),
          assertion(nonvar(E)),
          E = placekb_error(Msg),
          assertion(sub_string(Msg, _, _, _, "ALICE")),
          assertion(sub_string(Msg, _, _, _, "THOMAS")),
          placement_costmap(spoon, [model(thesis), human('ALICE'), grid(false)], costmap(AC, none)),
          assertion(AC \== []),
          placement_costmap(spoon, [model(thesis), human('THOMAS'), grid(false)], costmap(TC, none)),
          assertion(AC \== TC) ),
        ( placekb_close, remove_db(Db) )).

:- end_tests(costmap_keys).
