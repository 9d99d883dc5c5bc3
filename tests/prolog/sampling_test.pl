% costmap_sample/2,3 and costmap_samples/3,4 on hand-built costmap terms of both forms
% (SPEC §5): the components' shares follow their weights, spread(F) shrinks the sample
% covariance by F^2 without changing the shares, a keep-out is never overlapped and a
% masked component gets no share, and the options are checked. Expected values are the
% terms' own weights and covariances, and geometry computed here.
:- use_module(library(plunit)).
:- use_module(library(lists)).
:- use_module(library(apply)).
:- use_module(library(placekb)).

:- begin_tests(sampling).

% Three components 1 m apart on x with 1 cm deviations: a pose's component is round(X).
mixture([component(0, 0.5, mean(0, 0), cov(0.0001, 0, 0.0001), yaw(0, 4)),
         component(1, 0.3, mean(1, 0), cov(0.0001, 0, 0.0001), yaw(0, 4)),
         component(2, 0.2, mean(2, 0), cov(0.0001, 0, 0.0001), yaw(0, 4))]).

counts(Poses, [N0, N1, N2]) :-
    foldl([pose(X, _, _), [A0, A1, A2], C]>>
          (   K is round(X),
              (   K =:= 0 -> C = [B0, A1, A2], B0 is A0 + 1
              ;   K =:= 1 -> C = [A0, B1, A2], B1 is A1 + 1
              ;   K =:= 2 -> C = [A0, A1, B2], B2 is A2 + 1
              )
          ), Poses, [0, 0, 0], [N0, N1, N2]).

% Pearson's statistic against shares Ws; the 0.999 quantiles of chi-square with 1 and 2
% degrees of freedom are 10.828 and 13.816 (printed tables).
chi2(Counts, Ws, Stat) :-
    sum_list(Counts, N), sum_list(Ws, WT),
    foldl([O, W, S0, S]>>(E is N * W / WT, S is S0 + (O - E)**2 / E), Counts, Ws, 0, Stat).

cov_xx(Poses, Vxx) :-
    length(Poses, N),
    foldl([pose(X, _, _), S0, S]>>(S is S0 + X), Poses, 0, SX), MX is SX / N,
    foldl([pose(X, _, _), S0, S]>>(S is S0 + (X - MX)**2), Poses, 0, SS),
    Vxx is SS / (N - 1).

resultant(Poses, R) :-
    length(Poses, N),
    foldl([pose(_, _, T), C0-S0, C-S]>>(C is C0 + cos(T), S is S0 + sin(T)), Poses, 0-0, C-S),
    R is sqrt(C*C + S*S) / N.

test(shares_follow_the_weights) :-
    mixture(Cs),
    forall(member(M, [costmap(Cs, none), costmap(Cs, none, keepout(circle(0.01), []))]),
           ( costmap_seed(1),
             costmap_samples(M, 20000, Ps),
             counts(Ps, Ns),
             chi2(Ns, [0.5, 0.3, 0.2], X2),
             assertion(X2 < 13.816) )).

test(spread_shrinks_the_covariance_not_the_shares) :-
    mixture(Cs),
    forall(member(M, [costmap(Cs, none), costmap(Cs, none, keepout(circle(0.01), []))]),
           ( costmap_seed(2),
             costmap_samples(M, 20000, [spread(0.5)], Ps),
             counts(Ps, Ns),
             chi2(Ns, [0.5, 0.3, 0.2], X2),
             assertion(X2 < 13.816),
             include([pose(X, _, _)]>>(round(X) =:= 0), Ps, P0),
             length(P0, N0),
             cov_xx(P0, V),
             % F^2 * 1e-4 = 2.5e-5; standard error of a variance var * sqrt(2/n)
             assertion(abs(V - 2.5e-5) < 5 * 2.5e-5 * sqrt(2 / N0)) )).

test(spread_one_is_the_default) :-
    mixture(Cs),
    costmap_seed(3), costmap_samples(costmap(Cs, none), 20, A),
    costmap_seed(3), costmap_samples(costmap(Cs, none), 20, [spread(1)], B),
    costmap_seed(3), findall(P, (between(1, 20, _), costmap_sample(costmap(Cs, none), [], P)), C),
    assertion(A == B), assertion(A == C).

test(spread_tightens_the_yaw) :-
    C = [component(0, 1.0, mean(0, 0), cov(0.0001, 0, 0.0001), yaw(1.0, 2))],
    costmap_seed(4), costmap_samples(costmap(C, none), 20000, P1),
    costmap_seed(4), costmap_samples(costmap(C, none), 20000, [spread(0.5)], P2),
    resultant(P1, R1), resultant(P2, R2),
    % I1(k)/I0(k): 0.6978 for kappa 2, 0.9352 for kappa 8 = 2 / 0.5^2
    assertion(abs(R1 - 0.6978) < 0.01),
    assertion(abs(R2 - 0.9352) < 0.01).

test(keepout_masks_a_component) :-
    mixture(Cs),
    M = costmap(Cs, none, keepout(circle(0.002), [placed('Plate', 0.0, 0.0, 0.0, circle(0.4))])),
    costmap_seed(5),
    costmap_samples(M, 20000, [spread(0.8)], Ps),
    length(Ps, 20000),
    forall(member(pose(X, Y, _), Ps), assertion(sqrt(X*X + Y*Y) >= 0.201)),
    counts(Ps, [N0, N1, N2]),
    assertion(N0 =:= 0),
    chi2([N1, N2], [0.3, 0.2], X2),
    assertion(X2 < 10.828).

test(no_room_fails) :-
    mixture(Cs),
    M = costmap(Cs, none, keepout(circle(0.01), [placed('Table', 1.0, 0.0, 0.0, circle(5))])),
    \+ costmap_sample(M, [spread(0.5)], _),
    costmap_samples(M, 3, [spread(0.5)], E),
    assertion(E == []).

test(empty_costmap) :-
    \+ costmap_sample(costmap([], none), [spread(0.5)], _),
    costmap_samples(costmap([], none), 3, [spread(0.5)], E),
    assertion(E == []).

test(spread_zero, [error(domain_error(placekb_spread, 0), _)]) :-
    mixture(Cs), costmap_sample(costmap(Cs, none), [spread(0)], _).
test(spread_above_one, [error(domain_error(placekb_spread, 1.5), _)]) :-
    mixture(Cs), costmap_samples(costmap(Cs, none), 2, [spread(1.5)], _).
test(spread_nan, [error(domain_error(placekb_spread, _), _)]) :-
    mixture(Cs), F is nan, costmap_sample(costmap(Cs, none), [spread(F)], _).
test(spread_not_a_number, [error(type_error(number, wide), _)]) :-
    mixture(Cs), costmap_sample(costmap(Cs, none), [spread(wide)], _).
test(spread_unbound, [error(instantiation_error, _)]) :-
    mixture(Cs), costmap_sample(costmap(Cs, none), [spread(_)], _).
test(unknown_option, [error(domain_error(placekb_option, sharpen(4)), _)]) :-
    mixture(Cs), costmap_sample(costmap(Cs, none), [sharpen(4)], _).
test(options_not_a_list, [error(type_error(list, spread(0.5)), _)]) :-
    mixture(Cs), costmap_sample(costmap(Cs, none), spread(0.5), _).

:- end_tests(sampling).
