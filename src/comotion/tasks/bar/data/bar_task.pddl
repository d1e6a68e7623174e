; Bar insertion domain of the central executive (comotion.task): a pair of arms picks a long
; item up from where it lies, carries it to another location (over whatever is in the way),
; inserts its end into a socket there and lets go. Locations are constants grounded from
; experience (S4): the object-location memory's pickup and putdown observations.
(define (domain bar-insertion)
  (:requirements :strips :typing)
  (:types item location arms)
  (:predicates
    (at ?x - item ?y - location)
    (holding ?h - arms ?x - item)
    (free ?h - arms)
    (over ?x - item ?y - location)
    (inserted ?x - item ?y - location))
  (:action pickup-bar
    :parameters (?x - item ?y - location ?h - arms)
    :precondition (and (at ?x ?y) (free ?h))
    :effect (and (holding ?h ?x) (over ?x ?y) (not (at ?x ?y)) (not (free ?h))))
  (:action carry-bar
    :parameters (?x - item ?from - location ?to - location ?h - arms)
    :precondition (and (holding ?h ?x) (over ?x ?from))
    :effect (and (over ?x ?to) (not (over ?x ?from))))
  (:action insert-bar
    :parameters (?x - item ?y - location ?h - arms)
    :precondition (and (holding ?h ?x) (over ?x ?y))
    :effect (inserted ?x ?y))
  (:action release-bar
    :parameters (?x - item ?y - location ?h - arms)
    :precondition (and (holding ?h ?x) (inserted ?x ?y))
    :effect (and (at ?x ?y) (free ?h) (not (holding ?h ?x)) (not (over ?x ?y)))))
