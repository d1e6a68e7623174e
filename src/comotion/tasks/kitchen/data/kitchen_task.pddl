; Kitchen task domain of the central executive (comotion.task): a robot with hands picks up,
; puts down and hands over items; locations are constants grounded from experience (S4).
; pickup/putdown keep the names and parameters of comotion.spatial's domain so that their
; observations are support actions of the object-location memory.
(define (domain kitchen-task)
  (:requirements :strips :typing)
  (:types item location hand person)
  (:predicates
    (at ?x - item ?y - location)
    (holding ?z - hand ?x - item)
    (free ?z - hand)
    (has ?p - person ?x - item))
  (:action pickup
    :parameters (?x - item ?y - location ?z - hand)
    :precondition (and (at ?x ?y) (free ?z))
    :effect (and (holding ?z ?x) (not (at ?x ?y)) (not (free ?z))))
  (:action putdown
    :parameters (?x - item ?y - location ?z - hand)
    :precondition (holding ?z ?x)
    :effect (and (at ?x ?y) (free ?z) (not (holding ?z ?x))))
  (:action handover
    :parameters (?x - item ?z - hand ?p - person)
    :precondition (holding ?z ?x)
    :effect (and (has ?p ?x) (free ?z) (not (holding ?z ?x)))))
