"""Lessons: the project's published and reference results as one-click teaching scenarios.

:mod:`.lesson` defines a lesson (:class:`Lesson`, its expected values :class:`Expected`),
:mod:`.catalogue` holds the lessons (:data:`LESSONS`), :mod:`.values` computes each lesson's
compared values through the engine (:func:`check_lesson`).
"""
from engine.lessons.catalogue import LESSONS, lesson, lesson_ids
from engine.lessons.lesson import VIEWS, Expected, Lesson
from engine.lessons.values import ComparedValue, LessonCheck, check_lesson

__all__ = ["LESSONS", "lesson", "lesson_ids", "Lesson", "Expected", "VIEWS", "ComparedValue", "LessonCheck",
           "check_lesson"]
