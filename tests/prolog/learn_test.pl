% placekb_learn/1, placement_component/7 and placement_relation/5 on the real thesis CSV
% (imported with the placekb CLI). Expectations are recomputed in Prolog from the
% component terms: weights sum to 1, relations follow the nearest-mean rule.
:- use_module(library(plunit)).
:- use_module(library(lists)).
:- use_module(library(apply)).
:- use_module(library(process)).
:- use_module(library(readutil)).
:- use_module(library(placekb)).
:- use_module(placekb_test_util).

:- shared_file_or_skip('thesis_placements.csv', _).

cli(Args) :-
    (   getenv('PLACEKB_BUILD_DIR', Build) -> true ; Build = build ),
    directory_file_path(Build, placekb, Exe),
    process_create(Exe, Args, [stdout(null), stderr(null), process(Pid)]),
    process_wait(Pid, exit(0)).

setup :-
    shared_file_or_skip('thesis_placements.csv', Csv),
    temp_store(Db),
    cli(['--db', Db, 'import-csv', Csv]),
    nb_setval(learn_test_db, Db),
    placekb_open(Db).

cleanup :-
    placekb_close,
    nb_getval(learn_test_db, Db),
    remove_store(Db).

:- begin_tests(learn, [setup(setup), cleanup(cleanup)]).

test(learn_then_reuse, [R1-R2 == learn_report(20, 0, 0)-learn_report(0, 20, 0)]) :-
    placekb_learn([report(R1)]),
    placekb_learn([report(R2)]).

test(four_bowl_seats, [N == 4]) :-
    aggregate_all(count,
                  placement_component(key(_, _, _, _, 'BowlLarge'), destination, _, _, _, _, _),
                  N).

test(weights_sum_to_one, [forall(member(T, ['BowlLarge', 'SpoonSoup', 'Cup']))]) :-
    findall(W, placement_component(key(_, _, _, _, T), destination, _, W, _, _, _), Ws),
    sum_list(Ws, S),
    abs(S - 1.0) < 1.0e-9.

test(component_terms) :-
    placement_component(key(K, H, C, Tb, 'SpoonSoup'), destination, 0, W, mean(X, Y),
                        cov(XX, XY, YY), yaw(Mu, Kappa)),
    atom(K), atom(H), atom(C), atom(Tb),
    maplist(float, [W, X, Y, XX, XY, YY, Mu, Kappa]),
    XX > 0, YY > 0, XX*YY - XY*XY > 0,
    Kappa > 0.

test(alias_type, [N == 4]) :-   % BOWL -> BowlLarge through the builtin aliases
    aggregate_all(count, placement_component(key(_, _, _, _, 'BOWL'), destination, _, _, _, _, _), N).

test(storage_one_component, [all(T-I == ['BowlLarge'-0])]) :-
    T = 'BowlLarge',
    placement_component(key(_, _, _, _, T), storage, I, _, _, _, _).

test(relations_nearest_mean, [forall(between(0, 3, I))]) :-
    Key = key(_, _, _, _, 'BowlLarge'),
    placement_relation(Key, 'BowlLarge', I, 'SpoonSoup', J),
    placement_component(key(_, _, _, _, 'BowlLarge'), destination, I, _, mean(AX, AY), _, _),
    findall(D-JJ, ( placement_component(key(_, _, _, _, 'SpoonSoup'), destination, JJ, _,
                                        mean(BX, BY), _, _),
                    D is sqrt((AX-BX)**2 + (AY-BY)**2) ),
            Ds),
    keysort(Ds, [_-Nearest|_]),
    J == Nearest.

test(relation_key4, [nondet]) :-
    placement_relation(key(_, _, _, _), 'SpoonSoup', 0, 'BowlLarge', _).

test(bad_role, [error(domain_error(_, _))]) :-
    placement_component(_, shelf, _, _, _, _, _).

test(bad_option, [error(domain_error(_, _))]) :-
    placekb_learn([criterion(aic)]).

test(bic_refits_destinations, [R == learn_report(10, 10, 0)]) :-
    placekb_learn([criterion(bic), report(R)]).

% Options are read as library(option) reads them (pl_support.h, read_options): Name =
% Value counts, the first occurrence wins, an element that is no option or unbound is an
% error. Before, Name = Value and such elements were ignored, the last occurrence won and
% on/off were booleans.
test(option_name_value, [error(domain_error(placekb_criterion, aic), _)]) :-
    placekb_learn([criterion = aic]).
test(option_not_option, [error(type_error(option, foo), _)]) :-
    placekb_learn([foo]).
test(option_unbound_element, [error(instantiation_error, _)]) :-
    placekb_learn([_]).
test(option_force_on, [error(type_error(boolean, on), _)]) :-
    placekb_learn([force(on)]).
test(first_option_wins, [R == learn_report(0, 20, 0)]) :-   % bic again: nothing to refit
    placekb_learn([criterion(bic), criterion(aic), report(R)]).

% Integer options have ranges, and say so (issue 15 item 11): a bigint or 2^32+1 is out
% of range instead of "integer expected, found ... (an integer)" or truncated to 1.
test(max_components_zero, [error(domain_error(between(1, 1000), 0), _)]) :-
    placekb_learn([max_components(0)]).
test(max_components_wraps, [error(domain_error(between(1, 1000), 4294967297), _)]) :-
    placekb_learn([max_components(4294967297)]).
test(min_samples_bigint, [error(domain_error(between(1, 2147483647), _), _)]) :-
    placekb_learn([min_samples(99999999999999999999999)]).
test(seed_negative, [error(domain_error(between(0, _), -1), _)]) :-
    placekb_learn([seed(-1)]).
test(replace_no_boolean, [error(type_error(boolean, yes), _)]) :-
    placekb_learn([replace(yes)]).

% Errors from placekb::Error name the predicate in their context (it was unbound).
test(error_context, [C = context(placekb:placement_component/7, Msg)]) :-
    catch(placement_component(_, shelf, _, _, _, _, _), error(_, C), true),
    C = context(_, Msg),
    assertion(string(Msg)).

:- end_tests(learn).

% Models are removed only when asked for (issue 15 item 3, SPEC §11): min_samples(100)
% would remove every model of the thesis data; without replace(true) the call raises an
% error naming them and the models stay; with it they go and the report counts them.
replace_setup :-
    shared_file_or_skip('thesis_placements.csv', Csv),
    temp_store(Db),
    cli(['--db', Db, 'import-csv', Csv]),
    nb_setval(learn_replace_db, Db),
    placekb_open(Db),
    placekb_learn([]).

replace_cleanup :-
    placekb_close,
    nb_getval(learn_replace_db, Db),
    remove_store(Db).

model_count(N) :-
    aggregate_all(count, placement_component(_, _, 0, _, _, _, _), N).

:- begin_tests(learn_replace, [setup(replace_setup), cleanup(replace_cleanup)]).

test(refuses_removal) :-
    model_count(N0),
    assertion(N0 == 20),
    catch(placekb_learn([min_samples(100)]), error(E, _), true),
    assertion(nonvar(E)),
    E = placekb_error(Msg),
    assertion(sub_string(Msg, _, _, _, "would remove 20 models")),
    assertion(sub_string(Msg, _, _, _, "BowlLarge destination")),
    assertion(sub_string(Msg, _, _, _, "replace(true)")),
    model_count(N1),
    assertion(N1 == 20).

test(replace_false_refuses, [error(placekb_error(_), _)]) :-
    placekb_learn([min_samples(100), replace(false)]).

test(replace_removes, [R == learn_report(0, 0, 20)]) :-
    placekb_learn([min_samples(100), replace(true), report(R)]),
    model_count(N),
    assertion(N == 0).

test(relearn_is_no_replacement, [R == learn_report(20, 0, 0)]) :-
    placekb_learn([report(R)]).

:- end_tests(learn_replace).
